# Benchmarks: not part of ctest. Run build/perf/csro_bench.
