# Benchmarks (Google Benchmark). Not tests: run bench/step_bench by hand; see README.
add_executable(step_bench step_bench.cc)
target_link_libraries(step_bench PRIVATE liftgym::client liftgym::server benchmark::benchmark)
liftgym_set_warnings(step_bench)
add_executable(tactile_bench tactile_bench.cc)
target_link_libraries(tactile_bench PRIVATE liftgym::env benchmark::benchmark Threads::Threads)
liftgym_set_warnings(tactile_bench)
