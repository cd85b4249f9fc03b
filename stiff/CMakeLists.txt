# rotordem_stiff: the SUNDIALS CVODE backend of core/run/integrators/implicit.h (see
# cvode_solver.h for why a library and why this one). Only this target sees SUNDIALS: the core
# stays Eigen-only. libsundials_cvode.so carries the serial N_Vector, the dense and band
# matrices and linear solvers it needs (Debian's packaging), so it is the one library linked.
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h REQUIRED)
find_library(SUNDIALS_CVODE_LIBRARY sundials_cvode REQUIRED)

add_library(rotordem_stiff STATIC cvode_solver.cc second_order_solver.cc)
target_include_directories(rotordem_stiff PUBLIC ${PROJECT_SOURCE_DIR}
  SYSTEM PRIVATE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(rotordem_stiff PUBLIC rotordem_core PRIVATE ${SUNDIALS_CVODE_LIBRARY}
  rotordem_warnings)
