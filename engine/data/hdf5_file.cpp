#include "engine/data/hdf5_file.hpp"

#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "engine/data/dataset_error.hpp"

namespace csro::h5 {

namespace {

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::f32:
      return "float32";
    case Kind::u8:
      return "uint8";
    case Kind::i32:
      return "int32";
  }
  return "?";
}

hid_t file_type(Kind k) {
  switch (k) {
    case Kind::f32:
      return H5T_IEEE_F32LE;
    case Kind::u8:
      return H5T_STD_U8LE;
    case Kind::i32:
      return H5T_STD_I32LE;
  }
  return -1;
}

hid_t memory_type(Kind k) {
  switch (k) {
    case Kind::f32:
      return H5T_NATIVE_FLOAT;
    case Kind::u8:
      return H5T_NATIVE_UINT8;
    case Kind::i32:
      return H5T_NATIVE_INT32;
  }
  return -1;
}

// "float64", "int8", "string", ... for messages
std::string describe_type(hid_t t) {
  const H5T_class_t cls = H5Tget_class(t);
  const std::size_t bits = H5Tget_size(t) * 8;
  switch (cls) {
    case H5T_FLOAT:
      return fmt::format("float{}", bits);
    case H5T_INTEGER:
      return fmt::format("{}int{}", H5Tget_sign(t) == H5T_SGN_NONE ? "u" : "", bits);
    case H5T_STRING:
      return "string";
    case H5T_ENUM:
      return fmt::format("enum ({} bits)", bits);
    case H5T_COMPOUND:
      return "compound";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length";
    default:
      return fmt::format("HDF5 type class {}", static_cast<int>(cls));
  }
}

bool type_matches(hid_t t, Kind k) {
  const H5T_class_t cls = H5Tget_class(t);
  const std::size_t size = H5Tget_size(t);
  switch (k) {
    case Kind::f32:
      return cls == H5T_FLOAT && size == 4;
    // h5py's uint8 and int8 both hold 0/1 flags; the values are checked after reading
    case Kind::u8:
      return cls == H5T_INTEGER && size == 1;
    case Kind::i32:
      return cls == H5T_INTEGER && size == 4 && H5Tget_sign(t) == H5T_SGN_2;
  }
  return false;
}

}  // namespace

std::string reason() {
  std::string out;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e->desc != nullptr) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &out);
  H5Eclear2(H5E_DEFAULT);
  return out.empty() ? std::string("no detail from HDF5") : out;
}

// ---- writing ---------------------------------------------------------------------------------

void write_key(hid_t fid, const std::string& file, const char* key, Kind kind, std::size_t rows,
               std::size_t width, bool matrix, const void* data) {
  const hsize_t dims[2] = {rows, width};
  Hid space(H5Screate_simple(matrix ? 2 : 1, dims, nullptr), H5Sclose);
  // no modification times in object headers: the same data gives the same bytes
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!space.ok() || !dcpl.ok() || H5Pset_obj_track_times(dcpl.get(), 0) < 0) {
    throw_dataset_error(file, key, "HDF5 set-up failed: " + reason(), {}, {}, 1);
  }
  Hid dset(H5Dcreate2(fid, key, file_type(kind), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (!dset.ok()) throw_dataset_error(file, key, "cannot create dataset: " + reason(), {}, {}, 1);
  if (H5Dwrite(dset.get(), memory_type(kind), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    throw_dataset_error(file, key, "write failed: " + reason(), {}, {}, 1);
  }
}

void write_attr(hid_t fid, const std::string& file, const char* name, hid_t ftype, hid_t mtype,
                hid_t space, const void* data) {
  Hid attr(H5Acreate2(fid, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  // a null dataspace holds no values: there is nothing to write
  if (!attr.ok() || (data != nullptr && H5Awrite(attr.get(), mtype, data) < 0)) {
    throw_dataset_error(file, name, "cannot write attribute: " + reason(), {}, {}, 1);
  }
}

void write_int_attr(hid_t fid, const std::string& file, const char* name, std::int32_t v) {
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(fid, file, name, H5T_STD_I32LE, H5T_NATIVE_INT32, space.get(), &v);
}

// variable-length UTF-8, which h5py reads back as str
void write_string_attr(hid_t fid, const std::string& file, const char* name, const std::string& v) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!type.ok() || H5Tset_size(type.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    throw_dataset_error(file, name, "HDF5 set-up failed: " + reason(), {}, {}, 1);
  }
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const char* p = v.c_str();
  write_attr(fid, file, name, type.get(), type.get(), space.get(), &p);
}

void write_float_array_attr(hid_t fid, const std::string& file, const char* name,
                            std::span<const float> v) {
  const hsize_t dims[1] = {v.size()};
  // an empty attribute has a null dataspace (HDF5 has no zero-length simple one for attributes)
  Hid space(v.empty() ? H5Screate(H5S_NULL) : H5Screate_simple(1, dims, nullptr), H5Sclose);
  write_attr(fid, file, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, space.get(),
             v.empty() ? nullptr : v.data());
}

// ---- reading ---------------------------------------------------------------------------------

namespace {
// An attribute that must be one value of the given type class: opened, or one error naming it.
struct ScalarAttr {
  Hid attr, type, space;
};
ScalarAttr open_scalar_attr(hid_t fid, const std::string& file, const char* name,
                            H5T_class_t type_class, const char* dtype, const char* shape) {
  if (H5Aexists(fid, name) <= 0) throw_dataset_error(file, name, "missing attribute");
  Hid attr(H5Aopen(fid, name, H5P_DEFAULT), H5Aclose);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.ok() || !type.ok() || !space.ok())
    throw_dataset_error(file, name, "cannot open attribute: " + reason());
  if (H5Tget_class(type.get()) != type_class)
    throw_dataset_error(file, name, "wrong dtype", dtype, describe_type(type.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    throw_dataset_error(file, name, "wrong shape", shape,
                        fmt::format("{} values", H5Sget_simple_extent_npoints(space.get())));
  return {std::move(attr), std::move(type), std::move(space)};
}
}  // namespace

std::int32_t read_int_attr(hid_t fid, const std::string& file, const char* name) {
  // any integer width: h5py stores Python ints as int64
  const ScalarAttr a = open_scalar_attr(fid, file, name, H5T_INTEGER, "integer", "a scalar");
  const Hid& attr = a.attr;
  std::int64_t v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0)
    throw_dataset_error(file, name, "cannot read: " + reason());
  if (v < INT32_MIN || v > INT32_MAX)
    throw_dataset_error(file, name, "out of range", "an int32", fmt::format("{}", v));
  return static_cast<std::int32_t>(v);
}

std::string read_string_attr(hid_t fid, const std::string& file, const char* name) {
  const ScalarAttr a = open_scalar_attr(fid, file, name, H5T_STRING, "string", "a scalar string");
  const Hid &attr = a.attr, &type = a.type;
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable > 0) {
    Hid mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* p = nullptr;
    if (H5Aread(attr.get(), mem.get(), &p) < 0)
      throw_dataset_error(file, name, "cannot read: " + reason());
    std::string s = p != nullptr ? std::string(p) : std::string();
    H5free_memory(p);
    return s;
  }
  // fixed length: read the raw bytes and stop at the first NUL (or trailing pad)
  const std::size_t n = H5Tget_size(type.get());
  std::string s(n, '\0');
  if (H5Aread(attr.get(), type.get(), s.data()) < 0)
    throw_dataset_error(file, name, "cannot read: " + reason());
  s.resize(std::strlen(s.c_str()));
  if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) {
    while (!s.empty() && s.back() == ' ') s.pop_back();
  }
  return s;
}

std::vector<float> read_float_array_attr(hid_t fid, const std::string& file, const char* name) {
  if (H5Aexists(fid, name) <= 0) throw_dataset_error(file, name, "missing attribute");
  Hid attr(H5Aopen(fid, name, H5P_DEFAULT), H5Aclose);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.ok() || !type.ok() || !space.ok())
    throw_dataset_error(file, name, "cannot open attribute: " + reason());
  if (H5Tget_class(type.get()) != H5T_FLOAT) {
    throw_dataset_error(file, name, "wrong dtype", "float array", describe_type(type.get()));
  }
  const H5S_class_t cls = H5Sget_simple_extent_type(space.get());
  if (cls == H5S_NULL) return {};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (cls != H5S_SCALAR && rank != 1) {
    throw_dataset_error(file, name, "wrong rank", "a 1-d array", fmt::format("rank {}", rank));
  }
  std::vector<float> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!v.empty() && H5Aread(attr.get(), H5T_NATIVE_FLOAT, v.data()) < 0) {
    throw_dataset_error(file, name, "cannot read: " + reason());
  }
  return v;
}

template <class T>
void read_key(hid_t fid, const std::string& file, const char* key, Kind kind, bool matrix,
              std::size_t width, const char* width_name, hsize_t& rows, std::vector<T>& out) {
  const htri_t exists = H5Lexists(fid, key, H5P_DEFAULT);
  if (exists <= 0) throw_dataset_error(file, key, "missing key");
  Hid dset(H5Dopen2(fid, key, H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) throw_dataset_error(file, key, "cannot open dataset: " + reason());
  Hid type(H5Dget_type(dset.get()), H5Tclose);
  Hid space(H5Dget_space(dset.get()), H5Sclose);
  if (!type.ok() || !space.ok())
    throw_dataset_error(file, key, "cannot read the header: " + reason());
  if (!type_matches(type.get(), kind))
    throw_dataset_error(file, key, "wrong dtype", kind_name(kind), describe_type(type.get()));

  const int rank = H5Sget_simple_extent_ndims(space.get());
  const int want_rank = matrix ? 2 : 1;
  if (rank != want_rank) {
    throw_dataset_error(file, key, "wrong rank",
                        matrix ? fmt::format("rank 2 (N x {})", width) : std::string("rank 1 (N)"),
                        fmt::format("rank {}", rank));
  }
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (matrix && dims[1] != width) {
    throw_dataset_error(file, key, "wrong width", fmt::format("{} columns ({})", width, width_name),
                        fmt::format("{}", dims[1]));
  }
  if (rows == 0) {
    if (dims[0] == 0) throw_dataset_error(file, key, "empty dataset", "at least 1 row", "0");
    rows = dims[0];
  } else if (dims[0] != rows) {
    throw_dataset_error(file, key, "length mismatch",
                        fmt::format("{} rows (as in 'observations')", rows),
                        fmt::format("{}", dims[0]));
  }

  const hsize_t count[2] = {rows, matrix ? width : 1};
  // the sizes come from the file: they must describe bytes that are there before anything is
  // allocated for them (the writer stores every array contiguous and unfiltered)
  const hsize_t stored = H5Dget_storage_size(dset.get());
  hsize_t file_bytes = 0;
  if (H5Fget_filesize(fid, &file_bytes) < 0)
    throw_dataset_error(file, key, "cannot read the file's size: " + reason());
  if (rows > std::numeric_limits<hsize_t>::max() / count[1] / sizeof(T) ||
      stored != rows * count[1] * sizeof(T) || stored > file_bytes)
    throw_dataset_error(
        file, key,
        "the array's header and its stored bytes disagree (damaged or not written by csro)",
        fmt::format("{} x {} values of {} bytes", rows, count[1], sizeof(T)),
        fmt::format("{} bytes stored", stored));
  Hid mem(H5Screate_simple(want_rank, count, nullptr), H5Sclose);
  if (!mem.ok()) throw_dataset_error(file, key, "HDF5 set-up failed: " + reason());
  out.resize(static_cast<std::size_t>(rows * count[1]));
  if (H5Dread(dset.get(), memory_type(kind), mem.get(), space.get(), H5P_DEFAULT, out.data()) < 0) {
    throw_dataset_error(file, key, "read failed (corrupt data?): " + reason());
  }
}

template void read_key<float>(hid_t, const std::string&, const char*, Kind, bool, std::size_t,
                              const char*, hsize_t&, std::vector<float>&);
template void read_key<std::uint8_t>(hid_t, const std::string&, const char*, Kind, bool,
                                     std::size_t, const char*, hsize_t&,
                                     std::vector<std::uint8_t>&);
template void read_key<std::int32_t>(hid_t, const std::string&, const char*, Kind, bool,
                                     std::size_t, const char*, hsize_t&,
                                     std::vector<std::int32_t>&);

}  // namespace csro::h5
