// One tile's box of an atlas dataset (see tile_io.hpp).
#include "src/atlas/tile_io.hpp"

#include "src/atlas/h5.hpp"

namespace odeatlas {
namespace {

/// The dataset's space with the box selected, and the memory space of its values.
std::pair<h5::Handle, h5::Handle> select_box(hid_t dataset, const Box& box, const std::vector<hsize_t>& trailing) {
  std::vector<hsize_t> start, count;
  for (std::size_t k = 0; k < box.start.size(); ++k) {
    start.push_back(static_cast<hsize_t>(box.start[k]));
    count.push_back(static_cast<hsize_t>(box.count[k]));
  }
  for (hsize_t t : trailing) {
    start.push_back(0);
    count.push_back(t);
  }
  h5::Handle fspace(H5Dget_space(dataset), "dataspace");
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select tile");
  return {std::move(fspace), h5::simple_space(count)};
}

}  // namespace

void write_box(hid_t dataset, const Box& box, const std::vector<hsize_t>& trailing, hid_t mem_type, const void* data) {
  const auto [fspace, mspace] = select_box(dataset, box, trailing);
  h5::check(H5Dwrite(dataset, mem_type, mspace, fspace, H5P_DEFAULT, data), "write tile");
}

void read_box(hid_t dataset, const Box& box, const std::vector<hsize_t>& trailing, hid_t mem_type, void* data) {
  const auto [fspace, mspace] = select_box(dataset, box, trailing);
  h5::check(H5Dread(dataset, mem_type, mspace, fspace, H5P_DEFAULT, data), "read tile");
}

Box grid_points(const Box& problems, bool ensemble) {
  Box b = problems;
  if (ensemble) {
    b.start.pop_back();
    b.count.pop_back();
  }
  return b;
}

}  // namespace odeatlas
