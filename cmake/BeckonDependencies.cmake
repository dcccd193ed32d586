# Every third-party library beckon builds against, found once, as imported targets named
# beckon_dep::<name>. The heavy ones are options, ON by default; turned OFF, the libraries,
# plugins and tools that need them are left out of the build (docs/architecture.md lists which).
# With an option ON and its package missing, configuring stops and names the Debian package.
#
# Always needed: Cyclone DDS (the bus), yaml-cpp (configs), and three header-only libraries:
# nlohmann-json (the SDK's JSON type), CLI11 (every command line) and nanoflann (k-d trees).
find_package(CycloneDDS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(nanoflann REQUIRED PATHS /usr/share/nanoflann/cmake)
add_library(beckon_dep::nanoflann ALIAS nanoflann::nanoflann)

option(BECKON_WITH_POCKETSPHINX "speech.pocketsphinx, beckon::speech and beckon eval speech (libpocketsphinx-dev)" ON)
option(BECKON_WITH_ESPEAK "output.espeak (libespeak-ng-dev)" ON)
option(BECKON_WITH_OPENCV "PNG plots, occupancy maps and backend.navigation_sim (libopencv-{core,imgproc,imgcodecs}-dev)" ON)
option(BECKON_WITH_SNDFILE "beckon::audio: sound files (libsndfile1-dev) and resampling (libsoxr-dev); every audio plugin" ON)
option(BECKON_WITH_ALSA "audio.alsa, live microphones (libasound2-dev)" ON)
option(BECKON_WITH_OPENNI2 "skeleton.openni2, live Kinect skeletons (libopenni2-dev)" ON)
option(BECKON_WITH_PCL "beckon::handpose, gesture.handpose, cloud.file and beckon handpose (libpcl-dev)" ON)
option(BECKON_WITH_BEAST "backend.charlie and backend.charlie_sim: WebSocket (libboost-dev: Boost.Beast, Boost.Asio)" ON)

find_package(PkgConfig QUIET)

# beckon_missing(OPTION PACKAGE): stop with what to install, or which option turns it off.
function(beckon_missing option package)
  message(FATAL_ERROR "${option} is ON but ${package} is not installed: install it "
                      "(bash tools/setup.sh does) or configure with -D${option}=OFF")
endfunction()

# beckon_dep_library(NAME HEADER LIBRARY... [SUFFIX dir]): an imported target from one header and libraries.
function(beckon_dep_library name option package header)
  cmake_parse_arguments(ARG "" "SUFFIX" "LIBRARIES" ${ARGN})
  find_path(BECKON_${name}_INCLUDE_DIR ${header} PATH_SUFFIXES ${ARG_SUFFIX})
  set(libs)
  foreach(lib ${ARG_LIBRARIES})
    find_library(BECKON_${name}_${lib}_LIBRARY NAMES ${lib})
    if(NOT BECKON_${name}_${lib}_LIBRARY)
      beckon_missing(${option} ${package})
    endif()
    list(APPEND libs ${BECKON_${name}_${lib}_LIBRARY})
  endforeach()
  if(NOT BECKON_${name}_INCLUDE_DIR)
    beckon_missing(${option} ${package})
  endif()
  add_library(beckon_dep::${name} INTERFACE IMPORTED GLOBAL)
  # SYSTEM: their headers' warnings are not ours to fix.
  set_target_properties(beckon_dep::${name} PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${BECKON_${name}_INCLUDE_DIR}"
    INTERFACE_INCLUDE_DIRECTORIES "${BECKON_${name}_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${libs}")
endfunction()

if(BECKON_WITH_POCKETSPHINX)
  pkg_check_modules(BECKON_POCKETSPHINX QUIET pocketsphinx)
  if(NOT BECKON_POCKETSPHINX_FOUND)
    beckon_missing(BECKON_WITH_POCKETSPHINX "libpocketsphinx-dev (and pocketsphinx-en-us)")
  endif()
  # Debian's pocketsphinx.pc names /usr/include/sphinxbase, which its packages do not create.
  set(dirs)
  foreach(dir ${BECKON_POCKETSPHINX_INCLUDE_DIRS})
    if(IS_DIRECTORY ${dir})
      list(APPEND dirs ${dir})
    endif()
  endforeach()
  add_library(beckon_dep::pocketsphinx INTERFACE IMPORTED GLOBAL)
  set_target_properties(beckon_dep::pocketsphinx PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${dirs}" INTERFACE_INCLUDE_DIRECTORIES "${dirs}"
    INTERFACE_LINK_LIBRARIES "${BECKON_POCKETSPHINX_LINK_LIBRARIES}")
endif()
if(BECKON_WITH_ESPEAK)
  beckon_dep_library(espeak BECKON_WITH_ESPEAK libespeak-ng-dev espeak-ng/speak_lib.h LIBRARIES espeak-ng)
endif()
if(BECKON_WITH_OPENCV)
  # Debian's libopencv-{core,imgproc,imgcodecs}-dev ship no CMake package (that comes with the
  # much larger libopencv-dev), so the three libraries are found directly.
  beckon_dep_library(opencv BECKON_WITH_OPENCV "libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev"
    opencv2/imgcodecs.hpp SUFFIX opencv4 LIBRARIES opencv_imgcodecs opencv_imgproc opencv_core)
endif()
if(BECKON_WITH_SNDFILE)
  beckon_dep_library(sndfile BECKON_WITH_SNDFILE libsndfile1-dev sndfile.h LIBRARIES sndfile)
  beckon_dep_library(soxr BECKON_WITH_SNDFILE libsoxr-dev soxr.h LIBRARIES soxr)
endif()
if(BECKON_WITH_ALSA)
  beckon_dep_library(alsa BECKON_WITH_ALSA libasound2-dev alsa/asoundlib.h LIBRARIES asound)
endif()
if(BECKON_WITH_OPENNI2)
  beckon_dep_library(openni2 BECKON_WITH_OPENNI2 libopenni2-dev OpenNI.h SUFFIX openni2 LIBRARIES OpenNI2)
endif()
if(BECKON_WITH_PCL)
  # Only the components beckon uses: PCL's full set pulls in VTK and its visualisation.
  find_package(PCL 1.12 QUIET COMPONENTS common kdtree search segmentation features filters io)
  if(NOT PCL_FOUND)
    beckon_missing(BECKON_WITH_PCL libpcl-dev)
  endif()
  add_library(beckon_dep::pcl INTERFACE IMPORTED GLOBAL)
  # PCL_DEFINITIONS carries flags such as -march=native on some builds: not taken, so binaries
  # stay portable; the include directories are SYSTEM (their warnings are not ours).
  set_target_properties(beckon_dep::pcl PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}"
    INTERFACE_INCLUDE_DIRECTORIES "${PCL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${PCL_LIBRARIES}")
endif()
if(BECKON_WITH_BEAST)
  # Boost.Beast and Boost.Asio are header-only in Boost 1.74 (Debian 12's libboost-dev).
  find_path(BECKON_BEAST_INCLUDE_DIR boost/beast/websocket.hpp)
  if(NOT BECKON_BEAST_INCLUDE_DIR)
    beckon_missing(BECKON_WITH_BEAST libboost-dev)
  endif()
  add_library(beckon_dep::beast INTERFACE IMPORTED GLOBAL)
  set_target_properties(beckon_dep::beast PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${BECKON_BEAST_INCLUDE_DIR}"
    INTERFACE_INCLUDE_DIRECTORIES "${BECKON_BEAST_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES Threads::Threads)
endif()
