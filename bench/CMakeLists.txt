# Benchmarks of the DEM core (bench/README.md). Built with DEMFEM_BUILD_BENCH=ON.
add_executable(bench_settled_bed settled_bed.cc)
target_link_libraries(bench_settled_bed PRIVATE demfem_dem)
# The coupler's cost against the DEM's substeps (issue 26).
add_executable(bench_coupled_bar coupled_bar.cc)
target_link_libraries(bench_coupled_bar PRIVATE demfem_studies)
# The clock rate and memory bandwidth of one core (bench/README.md, "Where the time goes").
add_executable(bench_machine_limits machine_limits.cc)
target_link_libraries(bench_machine_limits PRIVATE demfem_flags)
