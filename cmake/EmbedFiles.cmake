# cmake -DOUTPUT=file.cpp -DNAMESPACE=ns -DFUNCTION=name -DFILES="a;b" -P EmbedFiles.cmake
# Writes a C++ source whose function returns {name, text} for each file, so
# that the binary carries them (the firmware runtime that xpmc export
# firmware writes beside the tables).
set(body "")
foreach(path IN LISTS FILES)
  get_filename_component(name "${path}" NAME)
  file(READ "${path}" text)
  string(FIND "${text}" ")xpmc_embed\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${path} contains the raw-string delimiter")
  endif()
  string(APPEND body "      {\"${name}\", R\"xpmc_embed(${text})xpmc_embed\"},\n")
endforeach()
file(WRITE "${OUTPUT}.tmp" "// Generated from fsm_export/runtime/ by cmake/EmbedFiles.cmake: do not edit.
#include <string>
#include <utility>
#include <vector>

namespace ${NAMESPACE} {

const std::vector<std::pair<std::string, std::string>>& ${FUNCTION}() {
  static const std::vector<std::pair<std::string, std::string>> files{
${body}  };
  return files;
}

}  // namespace ${NAMESPACE}
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
