find_package(benchmark REQUIRED)

add_executable(flinq_bench
  bench_lq_solver.cpp
  bench_solve.cpp
  bench_scaling.cpp
  bench_mpc.cpp
)
target_link_libraries(flinq_bench PRIVATE flinq::experiments benchmark::benchmark_main)
target_link_libraries(flinq_bench PRIVATE flinq::mpc flinq::lq_dense)
flinq_set_warnings(flinq_bench)
add_executable(flinq_bench_quadraticize bench_quadraticize.cpp)
target_link_libraries(flinq_bench_quadraticize PRIVATE flinq::experiments benchmark::benchmark_main)
flinq_set_warnings(flinq_bench_quadraticize)
# The LQ solve alone, buildable without the other benchmark families.
add_executable(flinq_bench_lq bench_lq_solver.cpp)
target_link_libraries(flinq_bench_lq PRIVATE flinq::lq_dense benchmark::benchmark_main)
flinq_set_warnings(flinq_bench_lq)
