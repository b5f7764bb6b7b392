# ---- engine benchmark (core) ----
add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE sphdrop_core)

# ---- render benchmark (render module; issue 4) ----
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE sphdrop_render)
# ---- end render benchmark ----

# ---- job-store benchmark (issue 10): submit latency, claims/s; bench/scale-out.sh runs it ----
add_executable(store_bench store_bench.cpp)
target_link_libraries(store_bench PRIVATE sphdrop_jobs)
add_executable(neighbor_bench neighbor_bench.cpp)
target_link_libraries(neighbor_bench PRIVATE sphdrop_core)
