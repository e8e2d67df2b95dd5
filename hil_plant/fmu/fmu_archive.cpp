#include "hil_plant/fmu/fmu_archive.hpp"

#include <sys/stat.h>
#include <zip.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace hil::fmu {
namespace {

namespace fs = std::filesystem;
using UnpackResult = host::Result<std::unique_ptr<UnpackedFmu>>;

// A relative name whose every component is a plain name.
bool SafeEntryName(const std::string& name) {
  if (name.empty() || name[0] == '/' || name.find('\\') != std::string::npos) return false;
  std::stringstream parts(name);
  std::string part;
  while (std::getline(parts, part, '/')) {
    if (part == "..") return false;
  }
  return true;
}

host::Status ExtractEntry(zip_t* zip, zip_uint64_t index, const std::string& name,
                          const fs::path& target, const std::string& fmu) {
  std::error_code ec;
  if (name.back() == '/') {
    fs::create_directories(target / name, ec);
    return ec ? host::Status::Fail(fmu, name + ": cannot create folder: " + ec.message())
              : host::Status();
  }
  const fs::path out = target / name;
  fs::create_directories(out.parent_path(), ec);
  zip_file_t* in = zip_fopen_index(zip, index, 0);
  if (in == nullptr) return host::Status::Fail(fmu, name + ": " + zip_strerror(zip));
  std::ofstream file(out, std::ios::binary);
  std::vector<char> buffer(1 << 16);
  zip_int64_t n = 0;
  while (file && (n = zip_fread(in, buffer.data(), buffer.size())) > 0) {
    file.write(buffer.data(), n);
  }
  const bool read_failed = n < 0;
  zip_fclose(in);
  file.close();
  if (read_failed) return host::Status::Fail(fmu, name + ": corrupt entry in the archive");
  if (!file) return host::Status::Fail(out.string(), "cannot write the unpacked file");
  return {};
}

}  // namespace

UnpackResult UnpackedFmu::Unpack(const std::string& fmu_path, uint64_t max_bytes) {
  int code = 0;
  zip_t* zip = zip_open(fmu_path.c_str(), ZIP_RDONLY, &code);
  if (zip == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    const std::string why = code == ZIP_ER_NOENT ? "no such file"
                            : code == ZIP_ER_NOZIP ? "not a zip archive (an FMU is one)"
                                                   : zip_error_strerror(&error);
    zip_error_fini(&error);
    return UnpackResult::Fail({fmu_path, "", why});
  }
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/hil-fmu-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) {
    zip_close(zip);
    return UnpackResult::Fail({pattern, "", "cannot create a private folder to unpack into"});
  }
  std::unique_ptr<UnpackedFmu> unpacked(new UnpackedFmu(fmu_path, pattern));
  const zip_int64_t entries = zip_get_num_entries(zip, 0);
  uint64_t total = 0;
  for (zip_int64_t i = 0; i < entries; ++i) {
    zip_stat_t st;
    if (zip_stat_index(zip, static_cast<zip_uint64_t>(i), 0, &st) != 0 ||
        (st.valid & ZIP_STAT_NAME) == 0) {
      zip_close(zip);
      return UnpackResult::Fail({fmu_path, "", "an unreadable archive entry"});
    }
    const std::string name = st.name;
    total += (st.valid & ZIP_STAT_SIZE) ? st.size : 0;
    if (!SafeEntryName(name) || total > max_bytes) {
      zip_close(zip);
      return UnpackResult::Fail(
          {fmu_path, name,
           total > max_bytes ? "the archive unpacks to more than the limit"
                             : "an entry outside the archive's folder (absolute or '..')"});
    }
    const host::Status s =
        ExtractEntry(zip, static_cast<zip_uint64_t>(i), name, unpacked->dir_, fmu_path);
    if (!s) {
      zip_close(zip);
      return UnpackResult::Fail(s.error());
    }
  }
  zip_close(zip);
  return UnpackResult::Ok(std::move(unpacked));
}

UnpackedFmu::~UnpackedFmu() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

host::Result<std::string> UnpackedFmu::ReadText(const std::string& relative) const {
  std::ifstream in(fs::path(dir_) / relative, std::ios::binary);
  if (!in) return host::Result<std::string>::Fail({source_, relative, "missing from the FMU"});
  std::stringstream text;
  text << in.rdbuf();
  return host::Result<std::string>::Ok(text.str());
}

}  // namespace hil::fmu
