#include "common/host/output_files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace hil::host {

Status WriteTextFile(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) return Status::Fail(path, std::strerror(errno));
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
            std::fputc('\n', f) != EOF && std::fflush(f) == 0;
  int saved = errno;
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    saved = errno;
  }
  if (ok && std::rename(tmp.c_str(), path.c_str()) != 0) {
    ok = false;
    saved = errno;
  }
  if (ok) return Status();
  std::remove(tmp.c_str());
  return Status::Fail(path, std::strerror(saved));
}

Status WriteJsonFile(const std::string& path, const Json& json) {
  // nlohmann-json writes NaN/inf as null; replace invalid UTF-8 instead of throwing.
  return WriteTextFile(path, json.dump(2, ' ', false, Json::error_handler_t::replace));
}

Status MakeDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return ec ? Status::Fail(dir, ec.message()) : Status();
}

}  // namespace hil::host
