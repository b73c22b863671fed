#include <pntfuse/runtime/columns.hpp>
#include <pntfuse/runtime/plugin_call.hpp>
#include <pntfuse/runtime/state_layout.hpp>

#include <algorithm>
#include <stdexcept>

namespace pntfuse::runtime {

std::string plugin_who(const std::string& label, PluginKind kind) {
  return label + " (" + to_string(kind) + ")";
}

StateLayout::StateLayout(const std::vector<std::shared_ptr<const StateBlock>>& blocks,
                         const std::vector<std::shared_ptr<const MeasurementProcessor>>& processors) {
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const StateBlock* block = blocks[b].get();
    if (!block) throw std::invalid_argument("state block #" + std::to_string(b) + " is null");
    BlockSlice slice;
    slice.label = block->label();
    if (slice.label.empty()) throw std::invalid_argument("state block #" + std::to_string(b) + " has no label");
    for (const BlockSlice& other : blocks_)
      if (other.label == slice.label)
        throw std::invalid_argument("duplicate state block label '" + slice.label + "'");
    slice.who = plugin_who(slice.label, PluginKind::state_block);
    const std::vector<std::string> names = call_plugin(slice.who, [&] { return block->state_names(); });
    if (names.empty()) throw PluginCallError(slice.who + ": the block has no states");
    for (std::size_t i = 0; i < names.size(); ++i)
      if (std::find(names.begin(), names.begin() + static_cast<long>(i), names[i]) != names.begin() + static_cast<long>(i))
        throw PluginCallError(slice.who + ": duplicate state name '" + names[i] + "'");
    slice.offset = n_;
    slice.size = static_cast<int>(names.size());
    for (const std::string& name : names) state_names_.push_back(state_column(slice.label, name));
    n_ += slice.size;
    blocks_.push_back(std::move(slice));
  }

  for (std::size_t p = 0; p < processors.size(); ++p) {
    const MeasurementProcessor* processor = processors[p].get();
    if (!processor) throw std::invalid_argument("measurement processor #" + std::to_string(p) + " is null");
    ProcessorSlice slice;
    slice.label = processor->label().empty() ? "processor #" + std::to_string(p) : processor->label();
    slice.who = plugin_who(slice.label, PluginKind::measurement_processor);
    const std::vector<std::string> labels = call_plugin(slice.who, [&] { return processor->block_labels(); });
    if (labels.empty()) throw std::invalid_argument("measurement processor '" + slice.label + "' touches no state block");
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (std::find(labels.begin(), labels.begin() + static_cast<long>(i), labels[i]) != labels.begin() + static_cast<long>(i))
        throw std::invalid_argument("measurement processor '" + slice.label + "' names state block '" + labels[i] +
                                    "' twice");
      const auto it = std::find_if(blocks_.begin(), blocks_.end(),
                                   [&](const BlockSlice& s) { return s.label == labels[i]; });
      if (it == blocks_.end())
        throw std::invalid_argument("measurement processor '" + slice.label + "' names state block '" + labels[i] +
                                    "', which does not exist");
      slice.blocks.push_back(static_cast<std::size_t>(it - blocks_.begin()));
      slice.segments.push_back(Segment{it->offset, it->size});
      slice.n_touched += it->size;
    }
    int next = 0;
    slice.identity_routing = true;
    for (const Segment& s : slice.segments) {
      slice.identity_routing = slice.identity_routing && s.joint_offset == next;
      next += s.size;
    }
    slice.identity_routing = slice.identity_routing && next == n_;
    processors_.push_back(std::move(slice));
  }
}

void StateLayout::gather(std::size_t p, const Eigen::VectorXd& joint, Eigen::VectorXd& touched) const {
  const ProcessorSlice& slice = processors_[p];
  touched.resize(slice.n_touched);
  int col = 0;
  for (const Segment& s : slice.segments) {
    touched.segment(col, s.size) = joint.segment(s.joint_offset, s.size);
    col += s.size;
  }
}

}  // namespace pntfuse::runtime
