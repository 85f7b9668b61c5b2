# The black-box mutation test (issue 20): every reader of xpmc fed seeded
# mutations of real inputs; exit codes, signals, time, sanitizer reports and
# verdicts checked (mutate.py says what). Here a few cases per input kind on
# the sanitizer build; scripts/bootstrap.sh test runs a few hundred per kind
# on the release build.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME mutation.readers
         COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/mutate.py" $<TARGET_FILE:xpmc>
                 "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work" --cases 6 --seed 20 --timeout 120)
set_tests_properties(mutation.readers PROPERTIES TIMEOUT 900 LABELS mutation)
