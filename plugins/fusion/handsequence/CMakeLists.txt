# fusion.handsequence over beckon::handsequence. The shipped machine is configs/charlie's, found
# in the source tree or, installed, in share/beckon/charlie.
beckon_add_plugin(fusion_handsequence SOURCES handsequence.cpp LIBRARIES beckon::handsequence beckon::files)
target_compile_definitions(fusion_handsequence PRIVATE
  BECKON_HANDSEQUENCE_DIRS="${PROJECT_SOURCE_DIR}/configs/charlie:${CMAKE_INSTALL_FULL_DATADIR}/beckon/charlie")
install(FILES ${PROJECT_SOURCE_DIR}/configs/charlie/handsequence.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/charlie)
