# dcalnet::mcap — MCAP (https://mcap.dev/spec) writer and reader. Debian 12 ships no MCAP library, so
# this one is the project's; compression uses Debian's libzstd and liblz4 (frame format), CRC32 zlib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
add_library(dcalnet_mcap STATIC writer.cpp reader.cpp codec.cpp)
add_library(dcalnet::mcap ALIAS dcalnet_mcap)
target_include_directories(dcalnet_mcap PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dcalnet_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB dcalnet::warnings)
