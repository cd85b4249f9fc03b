// Small HDF5 C++ helpers shared by the result writers (api/result_hdf5.cc, api/sweep_output.cc):
// typed scalar attributes, 1-D datasets (large ones chunked and deflate-compressed) with their
// UDUNITS-2 `units` attribute (api/detail/hdf5_conventions.h), variable-length UTF-8 string
// datasets (text has no units) and attributes. Callers hold api::hdf5_mutex().
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <H5Cpp.h>

#include "api/detail/hdf5_conventions.h"

namespace rotordem::api::detail {

inline constexpr std::size_t kCompressMinElements = 4096;  // smaller datasets stay contiguous
inline constexpr hsize_t kChunkElements = 16384;           // 128 KiB of doubles per chunk
inline constexpr int kDeflateLevel = 4;                    // good ratio on smooth series, still fast

template <class T>
struct H5Types;
template <>
struct H5Types<double> {
  static const H5::PredType& file() { return H5::PredType::IEEE_F64LE; }
  static const H5::PredType& memory() { return H5::PredType::NATIVE_DOUBLE; }
};
template <>
struct H5Types<std::int64_t> {
  static const H5::PredType& file() { return H5::PredType::STD_I64LE; }
  static const H5::PredType& memory() { return H5::PredType::NATIVE_INT64; }
};
template <>
struct H5Types<int> {
  static const H5::PredType& file() { return H5::PredType::STD_I32LE; }
  static const H5::PredType& memory() { return H5::PredType::NATIVE_INT; }
};
template <>
struct H5Types<std::int8_t> {
  static const H5::PredType& file() { return H5::PredType::STD_I8LE; }
  static const H5::PredType& memory() { return H5::PredType::NATIVE_INT8; }
};

inline H5::StrType string_type() {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  return type;
}

inline void set_attribute(H5::H5Object& object, std::string_view name, const std::string& value) {
  const H5::StrType type = string_type();
  H5::Attribute attribute =
      object.createAttribute(std::string(name), type, H5::DataSpace(H5S_SCALAR));
  attribute.write(type, value);
}

template <class T>
void set_attribute(H5::H5Object& object, std::string_view name, const T& value) {
  H5::Attribute attribute =
      object.createAttribute(std::string(name), H5Types<T>::file(), H5::DataSpace(H5S_SCALAR));
  attribute.write(H5Types<T>::memory(), &value);
}

// A 1-D dataset; large ones are chunked and compressed. `units` is a unit of the writers'
// tables, stored in its UDUNITS-2 form; empty: no units attribute (mixed units, say why in a
// `comment`).
template <class T>
H5::DataSet write_array(H5::Group& group, std::string_view name, const T* data, std::size_t n,
                        std::string_view units) {
  const hsize_t dims[1] = {n};
  const H5::DataSpace space(1, dims);
  H5::DSetCreatPropList properties;
  if (n >= kCompressMinElements) {
    const hsize_t chunk[1] = {std::min<hsize_t>(n, kChunkElements)};
    properties.setChunk(1, chunk);
    if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
      properties.setShuffle();
      properties.setDeflate(kDeflateLevel);
    }
  }
  H5::DataSet dataset =
      group.createDataSet(std::string(name), H5Types<T>::file(), space, properties);
  if (n > 0) dataset.write(data, H5Types<T>::memory());
  if (!units.empty()) set_attribute(dataset, "units", udunits(units));
  return dataset;
}

template <class T>
H5::DataSet write_array(H5::Group& group, std::string_view name, const std::vector<T>& values,
                        std::string_view units) {
  return write_array(group, name, values.data(), values.size(), units);
}

// The C strings of `values`, for a variable-length string array.
inline std::vector<const char*> c_strings(const std::vector<std::string>& values) {
  std::vector<const char*> pointers;
  for (const std::string& s : values) pointers.push_back(s.c_str());
  return pointers;
}

inline H5::DataSpace array_space(std::size_t n) {
  const hsize_t dims[1] = {n};
  return H5::DataSpace(1, dims);
}

inline void write_string_dataset(H5::Group& group, std::string_view name,
                                 const std::vector<std::string>& values) {
  const H5::StrType type = string_type();
  H5::DataSet dataset = group.createDataSet(std::string(name), type, array_space(values.size()));
  if (!values.empty()) dataset.write(c_strings(values).data(), type);
}

inline void write_string_attribute(H5::H5Object& object, std::string_view name,
                            const std::vector<std::string>& values) {
  const H5::StrType type = string_type();
  H5::Attribute attribute =
      object.createAttribute(std::string(name), type, array_space(values.size()));
  if (!values.empty()) attribute.write(type, c_strings(values).data());
}


}  // namespace rotordem::api::detail
