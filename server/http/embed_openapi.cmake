# Writes OUTPUT, a C++ file defining rotordem::server::openapi_document() with the bytes of
# INPUT (api/openapi.json), as a byte array so that no character of the document needs escaping.
file(READ ${INPUT} _hex HEX)
string(LENGTH "${_hex}" _hex_length)
math(EXPR _size "${_hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _bytes "${_hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n"
       _bytes "${_bytes}")
file(WRITE ${OUTPUT} "// Generated from api/openapi.json by server/http/embed_openapi.cmake.\n"
  "#include <string_view>\n\n"
  "namespace rotordem::server {\n\n"
  "namespace {\nconstexpr char kDocument[${_size} + 1] = {\n${_bytes}0};\n}  // namespace\n\n"
  "std::string_view openapi_document() { return {kDocument, ${_size}}; }\n\n"
  "}  // namespace rotordem::server\n")
