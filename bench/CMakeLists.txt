# Benchmarks (Google Benchmark). Not tests: run bench/step_bench by hand; see README.
add_executable(step_bench step_bench.cc)
target_link_libraries(step_bench PRIVATE liftgym::client liftgym::server benchmark::benchmark)
liftgym_set_warnings(step_bench)
