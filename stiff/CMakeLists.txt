# rotordem_stiff: the SUNDIALS CVODES backend of core/run/integrators/implicit.h (see
# cvode_solver.h for why a library and why this one). Only this target sees SUNDIALS: the core
# stays Eigen-only. CVODES is CVODE plus forward sensitivity (the tangent vector of the bdf
# Lyapunov exponent); libsundials_cvodes.so carries the serial N_Vector, the dense and band
# matrices, linear and Newton solvers it needs (Debian's packaging), so it is the one library
# linked (it and libsundials_cvode define the same CVode* symbols: never link both).
find_path(SUNDIALS_INCLUDE_DIR cvodes/cvodes.h REQUIRED)
find_library(SUNDIALS_CVODES_LIBRARY sundials_cvodes REQUIRED)

add_library(rotordem_stiff STATIC cvode_solver.cc second_order_solver.cc)
target_include_directories(rotordem_stiff PUBLIC ${PROJECT_SOURCE_DIR}
  SYSTEM PRIVATE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(rotordem_stiff PUBLIC rotordem_core PRIVATE ${SUNDIALS_CVODES_LIBRARY}
  rotordem_warnings)
