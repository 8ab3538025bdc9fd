// The refined levels an atlas holds (docs/atlas.md, "Refined levels"), in batches: how many,
// each batch's level and plane (its points' lattice indices, the cells that made it), the
// levels rebuilt from those cells, and the job's driving fields' values in each batch, which
// the [refine] rules mark (the same bytes whatever ranks or tiles wrote them).
#pragma once

#include <hdf5.h>

#include <list>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "src/job/job.hpp"
#include "src/refine/refinement_marks.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas::refine {

/// The batches stored: /levels/1 .. /levels/N (0: none).
int stored_batches(hid_t file);

/// What the atlas says about its refinement: the refined axes' labels and the factor (empty and
/// 0 without levels).
struct StoredRefinement {
  std::vector<std::string> axes;
  int factor = 0;
  std::string rules;  ///< the [refine] table without levels and max_problems
};
StoredRefinement stored_refinement(hid_t file);

/// The lattice level of stored batch `batch`.
int stored_level(hid_t file, int batch);

/// Batch `batch`'s plane as stored (its points' lattice indices), for the refined axes and the
/// factor stored.
LevelPlane stored_plane(hid_t file, const Job& job, int batch);

/// The cells (of the level before the batch's) that made batch `batch`, as stored.
std::vector<LatticeIndex> stored_refined_cells(hid_t file, int batch);

/// The levels of batches 1 .. `batches` as stored, over a level 0 of na x nb points; only the
/// batches before the first one finer than `finest_level` (the atlas as a run of that many
/// levels made it).
Levels stored_levels(hid_t file, long long na, long long nb, int factor, int batches, int finest_level);

/// The plane of batch `batch` of level `level` over the job's refined axes, with these points.
LevelPlane job_plane(const Job& job, int level, int batch, std::vector<LatticeIndex> points);

/// The plane of the batch `levels` would add next for `next`.
LevelPlane next_plane(const Job& job, const Levels& levels, const NextBatch& next);

/// The marking rules of the job's [refine] table.
MarkRules mark_rules(const Job& job);

/// The job's driving fields' values in an atlas's batches, read as the marks ask for them, in
/// blocks of a dataset (a contiguous hyperslab of at most 2^20 values, 8 MiB: one frequency
/// pair's level-0 plane of the campaign, say) kept in a cache of at most 256 MiB (the least
/// recently used block goes first). Rank 0's memory for the marks is so bounded by the
/// cache and one block, whatever the atlas's size (docs/jobs.md, "Adaptive scans").
class DriverValues {
 public:
  /// 256 MiB of cache and blocks of 2^20 values unless ODEATLAS_MARKING_CACHE_BYTES and
  /// ODEATLAS_MARKING_BLOCK_VALUES say otherwise (tests make both tiny).
  explicit DriverValues(const Job& job);
  /// Batch `batch` of `levels` (0: level 0's grid; every batch in turn), complete in the atlas
  /// `file`, whose values the lookups below read from then on (`file` stays open while they do:
  /// a later read() names the file for every batch's values).
  void read(hid_t file, const Levels& levels, int batch);
  /// The value of driver `rule` at `at`, in slice `slice` of the other axes and members.
  double operator()(std::size_t rule, const PointAt& at, long long slice) const;

 private:
  /// One driver's dataset in one batch: its leading dimensions (the trailing one, if any, read
  /// at the driver's entry) and how its flat index splits into blocks.
  struct Source {
    std::string path;
    int trailing_index = -1;
    std::vector<hsize_t> dims;  ///< leading
    bool whole = false;         ///< the whole dataset is one block
    std::size_t split = 0;      ///< else: the dimension cut into pieces of `piece` (dims after it whole)
    hsize_t piece = 1, inner = 1, pieces = 1;
  };
  struct Block {
    std::vector<double> values;
    std::list<long long>::iterator age;
  };
  Source source(hid_t file, const std::string& group, const RefineDriver& d) const;
  /// Block `block_index` of `s`, cached under `key` (its batch, driver and block).
  const std::vector<double>& block(const Source& s, long long key, long long block_index) const;

  const Job& job_;
  long long members_, nb_;
  std::vector<long long> stride_;      ///< level 0's, per job axis
  std::vector<bool> per_grid_point_;   ///< per driver: without a member dimension
  std::vector<long long> points_;      ///< per batch
  std::vector<std::vector<Source>> sources_;  ///< [batch][driver]
  hid_t file_ = -1;
  std::size_t cache_bytes_;
  hsize_t block_values_;
  mutable std::unordered_map<long long, Block> blocks_;  ///< by (batch, driver, block) key
  mutable std::list<long long> ages_;                    ///< most recently used first
  mutable std::size_t held_ = 0;
  mutable long long last_key_ = -1;
  mutable const std::vector<double>* last_ = nullptr;
};

}  // namespace odeatlas::refine
