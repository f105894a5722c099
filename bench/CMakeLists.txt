# Benchmarks of the DEM core (bench/README.md). Built with DEMFEM_BUILD_BENCH=ON.
add_executable(bench_settled_bed settled_bed.cc)
target_link_libraries(bench_settled_bed PRIVATE demfem_dem)
