# Test areas; each has its own CMakeLists so that they can grow independently.
foreach(area core analysis shaft api validation server browser bench stiff docs deploy container)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
