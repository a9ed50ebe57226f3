// The HDF5 plumbing of the dataset files (internal to engine/data): a process-wide lock, owned
// identifiers, and the typed writes and checked reads of keys (N or N x width arrays) and root
// attributes. Every failure is a csro::Error naming the file and the key, carrying HDF5's
// innermost message (HDF5's own error printing is off while a Lock is held).
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <hdf5.h>

namespace csro::h5 {

// the serial HDF5 build is not thread-safe: one lock for every HDF5 call of engine/data, taken
// with HDF5's own error printing switched off (we report in our words instead)
class Lock {
 public:
  Lock() : guard_(mutex()) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    H5Eclear2(H5E_DEFAULT);
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> guard_;
};

// an owned HDF5 identifier
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid(hid_t id, Closer closer) noexcept : id_(id), closer_(closer) {}
  ~Hid() { close(); }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }

  hid_t get() const noexcept { return id_; }
  bool ok() const noexcept { return id_ >= 0; }
  herr_t close() noexcept {
    herr_t rc = 0;
    if (id_ >= 0) rc = closer_(id_);
    id_ = -1;
    return rc;
  }

 private:
  hid_t id_;
  Closer closer_;
};

// The innermost message of HDF5's error stack (the most specific one); clears the stack.
std::string reason();

// The element types of the dataset keys.
enum class Kind { f32, u8, i32 };

// ---- writing (exit code 1 on failure) ----

// A contiguous, unfiltered rows x width (matrix) or rows (vector) array, without modification
// times, so the same data gives the same bytes.
void write_key(hid_t fid, const std::string& file, const char* key, Kind kind, std::size_t rows,
               std::size_t width, bool matrix, const void* data);
void write_int_attr(hid_t fid, const std::string& file, const char* name, std::int32_t v);
// variable-length UTF-8, which h5py reads back as str
void write_string_attr(hid_t fid, const std::string& file, const char* name, const std::string& v);
void write_float_array_attr(hid_t fid, const std::string& file, const char* name,
                            std::span<const float> v);

// ---- reading (exit code 2: the file is wrong) ----

// Any integer width (h5py stores Python ints as int64), in int32 range.
std::int32_t read_int_attr(hid_t fid, const std::string& file, const char* name);
// Variable or fixed length.
std::string read_string_attr(hid_t fid, const std::string& file, const char* name);
// A 1-d float array, a scalar, or empty (null dataspace).
std::vector<float> read_float_array_attr(hid_t fid, const std::string& file, const char* name);

// Opens `key`, checks dtype, rank, width and length (rows == 0: this key sets the length) and
// that its stored bytes are there, then reads it into out. T is float, std::uint8_t or
// std::int32_t (matching kind).
template <class T>
void read_key(hid_t fid, const std::string& file, const char* key, Kind kind, bool matrix,
              std::size_t width, const char* width_name, hsize_t& rows, std::vector<T>& out);

}  // namespace csro::h5
