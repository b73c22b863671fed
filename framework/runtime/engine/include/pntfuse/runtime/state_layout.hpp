#pragma once
// The joint error state of a scenario: which block owns which rows, the qualified state names,
// and for each measurement processor the joint columns of the blocks it touches. Computed once
// (by the run plan) and shared, read-only, by the engine, both modes, the error budget and the
// outputs.
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/state_block.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace pntfuse::runtime {

// "<label> (<plugin kind>)": how errors name a plugin.
std::string plugin_who(const std::string& label, PluginKind kind);

// Rows [offset, offset + size) of the joint state belong to one block.
struct BlockSlice {
  std::string label;
  std::string who;
  int offset = 0;
  int size = 0;
};

// One touched block of a processor, in the processor's column order.
struct Segment {
  int joint_offset = 0;
  int size = 0;
};

struct ProcessorSlice {
  std::string label;
  std::string who;
  std::vector<std::size_t> blocks;  // indices into StateLayout::blocks(), block_labels() order
  std::vector<Segment> segments;    // parallel to `blocks`
  int n_touched = 0;
  bool identity_routing = false;    // touches every block in joint order: its H is already joint
};

class StateLayout {
 public:
  // Asks every block for its state names and every processor for its block labels (translating
  // plugin exceptions into PluginCallError). Throws std::invalid_argument for a null plugin, a
  // missing or duplicate label, or a processor naming an unknown block or a block twice.
  StateLayout(const std::vector<std::shared_ptr<const StateBlock>>& blocks,
              const std::vector<std::shared_ptr<const MeasurementProcessor>>& processors);

  int num_states() const { return n_; }
  const std::vector<BlockSlice>& blocks() const { return blocks_; }
  const std::vector<ProcessorSlice>& processors() const { return processors_; }
  // "<block label>.<state name>", in joint order.
  const std::vector<std::string>& state_names() const { return state_names_; }

  // touched = the joint rows processor `p` touches, in its column order (n_touched entries).
  void gather(std::size_t p, const Eigen::VectorXd& joint, Eigen::VectorXd& touched) const;

 private:
  std::vector<BlockSlice> blocks_;
  std::vector<ProcessorSlice> processors_;
  std::vector<std::string> state_names_;
  int n_ = 0;
};

}  // namespace pntfuse::runtime
