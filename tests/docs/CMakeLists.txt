# Documentation checks: every physics.md section the code cites exists in docs/physics.md.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME docs_physics_sections
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/physics_sections_test.py
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_physics_sections PROPERTIES LABELS unit TIMEOUT 60)
endif()
