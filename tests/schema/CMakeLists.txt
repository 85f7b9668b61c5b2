# The JSON documents xpmc writes, validated against schema/xpmc-output.schema.json
# (docs/json.md): validate_outputs.py runs the built xpmc over the examples and
# fixtures/, one group of commands per test so that they run in parallel, and
# checks that every document and trace file validates, that the variants the
# inputs were chosen for occur, and that the schema rejects mutated documents.
#
# They need Python's jsonschema (Debian: python3-jsonschema); without it they
# are skipped, saying so, except under CI (CI set), where its absence is a
# failure. The decision is taken when the test runs.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

foreach(group check simulate verify verify_smt diff export render report)
  add_test(NAME schema.${group}
           COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.py"
                   --xpmc $<TARGET_FILE:xpmc> --source-dir "${PROJECT_SOURCE_DIR}"
                   --work-dir "${CMAKE_CURRENT_BINARY_DIR}/work/${group}" ${group})
  set_tests_properties(schema.${group} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS schema)
endforeach()
