// The netCDF and CF attributes of an atlas (see cf_attributes.hpp).
#include "src/atlas/cf_attributes.hpp"

#include <fmt/format.h>

#include <cmath>
#include <ctime>
#include <sstream>
#include <vector>

#include "src/atlas/h5.hpp"
#include "src/util/build_info.hpp"

namespace odeatlas {
namespace {

constexpr signed char fill_i8 = -1;
constexpr int fill_i32 = -2147483647;
constexpr long long fill_i64 = -9223372036854775806LL;
const double fill_f64 = NAN;

/// The codes text of the field table ("-1 not computed, 0 completed, ...") as CF flags: the
/// values and blank-separated meanings, the fill value's code left out (it reads as missing).
void write_flags(hid_t dataset, const FieldSpec& spec) {
  std::vector<signed char> values;
  std::string meanings;
  std::stringstream codes(spec.codes);
  std::string entry;
  while (std::getline(codes, entry, ',')) {
    std::stringstream words(entry);
    long long code = 0;
    words >> code;
    std::string meaning, word;
    while (words >> word) meaning += (meaning.empty() ? "" : "_") + word;
    if (spec.element == Element::i8 && code == fill_i8) continue;
    values.push_back(static_cast<signed char>(code));
    meanings += (meanings.empty() ? "" : " ") + meaning;
  }
  h5::write_raw_attribute(dataset, "flag_values", H5T_STD_I8LE, H5T_NATIVE_SCHAR, {values.size()}, values.data());
  h5::write_attribute(dataset, "flag_meanings", meanings);
}

}  // namespace

const void* fill_value(Element e) {
  switch (e) {
    case Element::i8: return &fill_i8;
    case Element::i32: return &fill_i32;
    case Element::i64: return &fill_i64;
    case Element::f64: return &fill_f64;
  }
  return &fill_f64;
}

void write_field_attributes(hid_t dataset, const FieldLayout& layout, const std::string& auxiliary) {
  const FieldSpec& spec = field_spec(layout.field);
  h5::write_attribute(dataset, "long_name", std::string(spec.description));
  if (*spec.units) h5::write_attribute(dataset, "units", std::string(spec.units));
  h5::write_raw_attribute(dataset, "_FillValue", layout.file_type, layout.mem_type, {}, fill_value(spec.element));
  if (spec.codes) {
    if (spec.element != Element::i8) throw std::logic_error(std::string("field ") + spec.name + ": codes need int8 values");
    write_flags(dataset, spec);
    h5::write_attribute(dataset, "codes", std::string(spec.codes));
  }
  if (!auxiliary.empty()) h5::write_attribute(dataset, "coordinates", auxiliary);
}

std::string utc_timestamp(std::time_t t) {
  std::tm utc{};
  gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return stamp;
}

std::string history_line(const std::string& what) {
  return fmt::format("{}: {} ({})", utc_timestamp(std::time(nullptr)), what, build_name(build_description()));
}

void write_file_attributes(hid_t file, const Job& job, const std::string& history) {
  h5::write_attribute(file, "title", job.title.empty() ? "odeatlas atlas of the model " + job.model : job.title);
  if (!job.description.empty()) h5::write_attribute(file, "comment", job.description);
  h5::write_attribute(file, "history", history);
  h5::write_attribute(file, "source", build_name(build_description()));
  h5::write_attribute(file, "Conventions", std::string(cf_conventions));
}

}  // namespace odeatlas
