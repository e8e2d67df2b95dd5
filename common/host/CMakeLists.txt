# common/host/: HOST-ONLY code both Linux processes (hil-firmware, hil-plant)
# and hil-sim share, and no MCU image ever links: the SocketCAN transport, the
# clock and real-time setup, the command-line flags of the bus nodes, output
# files (JSON via nlohmann-json, text), exit codes, the scalar kind and the
# process-main helper. Errors are common/error's host::Error.
# It may use common/'s MCU-safe libraries, common/error and POSIX; never firmware/ or
# hil_plant/ (tests/architecture checks it).
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_library(hil_host STATIC socketcan_bus.cpp rt_setup.cpp output_files.cpp csv_stream.cpp
            stop_signal.cpp)
find_package(Threads REQUIRED)
target_link_libraries(hil_host PUBLIC hil_common hil_error nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
                      PRIVATE hil_warnings)

# Linking this replaces operator new and wraps malloc/calloc/realloc so the
# process can count its heap allocations (tests and hil-firmware use it).
add_library(hil_alloc_counter STATIC alloc_counter.cpp)
target_link_libraries(hil_alloc_counter PUBLIC hil_common PRIVATE hil_warnings)
target_link_options(hil_alloc_counter INTERFACE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

# MCAP records (mcap_writer.*): the project's own writer; zstd and lz4 chunk
# compression from Debian's libzstd and liblz4.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_library(hil_mcap STATIC mcap_writer.cpp)
target_link_libraries(hil_mcap PUBLIC hil_error PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 hil_warnings)
target_include_directories(hil_mcap PUBLIC ${PROJECT_SOURCE_DIR})
