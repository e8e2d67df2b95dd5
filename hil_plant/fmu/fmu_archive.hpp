// An FMU file unpacked to a private folder (mkdtemp under $TMPDIR, mode 0700)
// with libzip, removed again when the object goes. Entries that would land
// outside the folder (absolute names, "..") are refused, as are archives whose
// unpacked size passes a limit. HOST-ONLY.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/error/error.hpp"

namespace hil::fmu {

class UnpackedFmu {
 public:
  /// Unpacks `fmu_path`; errors name the file and the cause (missing, not a
  /// zip archive, an unsafe entry, a write failure).
  [[nodiscard]] static host::Result<std::unique_ptr<UnpackedFmu>> Unpack(
      const std::string& fmu_path, uint64_t max_bytes = uint64_t{2} << 30);
  ~UnpackedFmu();
  UnpackedFmu(const UnpackedFmu&) = delete;
  UnpackedFmu& operator=(const UnpackedFmu&) = delete;

  [[nodiscard]] const std::string& dir() const { return dir_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  /// The text of a file in the archive (modelDescription.xml), or an error.
  [[nodiscard]] host::Result<std::string> ReadText(const std::string& relative) const;

 private:
  UnpackedFmu(std::string source, std::string dir)
      : source_(std::move(source)), dir_(std::move(dir)) {}
  std::string source_;
  std::string dir_;
};

}  // namespace hil::fmu
