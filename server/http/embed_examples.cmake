# cmake -DOUTPUT=... -DDIR=api/examples -P embed_examples.cmake: the bundled examples (the
# valid ones, api/examples/*.json) as example_files() (server/http/embedded.h).
include(${CMAKE_CURRENT_LIST_DIR}/embed_files.cmake)
file(GLOB _examples "${DIR}/*.json")
list(SORT _examples)
rotordem_embed_files("${OUTPUT}" example_files "" ${_examples})
