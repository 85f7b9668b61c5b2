# The module graph (docs/architecture.md): which module may include and link
# which, and that private headers stay private; and the checker's own test.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture.layers
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME architecture.self_test COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
