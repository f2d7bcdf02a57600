#pragma once
// The dashboard's static files, embedded into the binary at build time (embed_assets.cmake):
// the page itself and uPlot from npm (services/web/ui/package-lock.json), so nothing is fetched
// from a CDN or the disk at run time.
#include <cstddef>
#include <string_view>

namespace dcalnet::web {

struct Asset {
  const char* path;  ///< e.g. "/index.html"
  const char* type;  ///< Content-Type
  const unsigned char* data;
  std::size_t size;
};
/// nullptr if there is no such file.
const Asset* find_asset(std::string_view path);

}  // namespace dcalnet::web
