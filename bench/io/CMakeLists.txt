# The write path: PNG encoder settings (zlib level, row filter, strategy) on real museum frames,
# per image kind: time, size and ratio against OpenImageIO's default in the same run; what the
# library's writers cost end to end, and the fsyncs of the atomic commit measured on their own.
if(TARGET synmov_raster)
  # The candidates are OpenImageIO settings, so the benchmark talks to it directly (through
  # pkg-config, as lib/render does: the imported target there is local to that folder).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
  add_executable(io_bench io_bench.cpp)
  target_link_libraries(io_bench PRIVATE synmov::world synmov::raster synmov::lib
                        PkgConfig::OIIO synmov_bench_harness synmov_compile_options)
endif()
