# beckon::speech: pocketsphinx decoding of a stream of audio chunks: the endpointer, the
# recogniser (grammar search, rejection, confidence, n-best) and the utterance stream shared by
# speech.pocketsphinx and beckon eval speech. pocketsphinx's headers stay in the .cpp files.
beckon_library(speech SOURCES src/endpointer.cpp src/recognizer.cpp src/stream.cpp
  PRIVATE beckon_dep::pocketsphinx)
