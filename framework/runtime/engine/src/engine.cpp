#include <pntfuse/runtime/engine.hpp>

#include <pntfuse/kalman.hpp>

#include <algorithm>
#include <utility>

namespace pntfuse::runtime {
namespace {

// Runs one plugin call; any exception becomes PluginCallError("<who>: what"), where `who` is
// "<label> (<plugin kind>)". PluginCallErrors raised deeper (e.g. by a processor's h_of_x called
// from inside the strategy) already name their plugin and pass through unchanged.
template <class F>
decltype(auto) call_plugin(const std::string& who, F&& f) {
  try {
    return f();
  } catch (const PluginCallError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginCallError(who + ": " + e.what());
  } catch (...) {
    throw PluginCallError(who + ": unknown exception");
  }
}

std::string who_of(const std::string& label, PluginKind kind) {
  return label + " (" + to_string(kind) + ")";
}

std::string shape(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + " x " + std::to_string(M.cols());
}

// Throws PluginCallError unless M is a finite, symmetric n x n matrix (symmetric to 1e-9 of its
// largest entry: plugins may build R, Qd with rounding).
void require_covariance(const std::string& who, const char* what, const Eigen::MatrixXd& M,
                        Eigen::Index n) {
  if (M.rows() != n || M.cols() != n)
    throw PluginCallError(who + ": " + what + " is " + shape(M) + ", expected " +
                          std::to_string(n) + " x " + std::to_string(n));
  if (!M.allFinite()) throw PluginCallError(who + ": " + what + " has non-finite entries");
  if (!is_symmetric(M)) throw PluginCallError(who + ": " + what + " is not symmetric");
}

// A touched block in a processor's column order: where its columns go in the joint state.
struct Segment {
  int joint_offset = 0;
  int size = 0;
};

void gather(const std::vector<Segment>& segments, const Eigen::VectorXd& joint,
            Eigen::VectorXd& touched) {
  int col = 0;
  for (const Segment& s : segments) {
    touched.segment(col, s.size) = joint.segment(s.joint_offset, s.size);
    col += s.size;
  }
}

struct BlockSlot {
  std::string label;
  std::string who;
  int offset = 0;
  int size = 0;
};

struct ProcessorSlot {
  std::string label;
  std::string who;
  std::string strategy_who;  // "<strategy> (fusion_strategy), update from '<processor>'"
  std::vector<Segment> segments;
  int n_touched = 0;
  bool identity_routing = false;  // touches every block in joint order: H is already joint
  Eigen::VectorXd x_touched;      // workspace
};

// Joint nonlinear propagation: each block's own function on its slice, Φ-slice for the others.
struct JointPropagation {
  struct Piece {
    int offset = 0;
    int size = 0;
    std::string who;
    std::function<Eigen::VectorXd(const Eigen::VectorXd&)> propagate;  // empty: use Phi
    Eigen::MatrixXd Phi;
  };
  std::vector<Piece> pieces;
  int n = 0;

  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const {
    if (x.size() != n)
      throw std::invalid_argument("joint propagate: state has " + std::to_string(x.size()) +
                                  " entries, expected " + std::to_string(n));
    Eigen::VectorXd out(n);
    for (const Piece& p : pieces) {
      if (!p.propagate) {
        out.segment(p.offset, p.size).noalias() = p.Phi * x.segment(p.offset, p.size);
        continue;
      }
      const Eigen::VectorXd slice = x.segment(p.offset, p.size);
      Eigen::VectorXd y = call_plugin(p.who, [&] { return p.propagate(slice); });
      if (y.size() != p.size)
        throw PluginCallError(p.who + ": propagate returned " + std::to_string(y.size()) +
                              " states, expected " + std::to_string(p.size));
      out.segment(p.offset, p.size) = y;
    }
    return out;
  }
};

}  // namespace

struct FusionEngine::Impl {
  std::vector<std::shared_ptr<const StateBlock>> blocks;
  std::vector<std::shared_ptr<const MeasurementProcessor>> processors;
  std::shared_ptr<FusionStrategy> strategy;
  std::string strategy_who;
  std::vector<BlockSlot> block_slots;
  std::vector<ProcessorSlot> processor_slots;
  std::vector<std::string> state_names;
  int n = 0;
  DiscreteDynamics joint;        // N x N, allocated once; off-diagonal blocks stay zero
  std::vector<int> term_block;   // block index of each joint.Qd_terms entry
  std::vector<std::function<Eigen::VectorXd(const Eigen::VectorXd&)>> block_propagate;  // workspace
};

FusionEngine::FusionEngine(std::vector<std::shared_ptr<const StateBlock>> blocks,
                           std::vector<std::shared_ptr<const MeasurementProcessor>> processors,
                           std::shared_ptr<FusionStrategy> strategy)
    : impl_(std::make_shared<Impl>()) {
  Impl& I = *impl_;
  if (!strategy) throw std::invalid_argument("fusion engine: no fusion strategy");
  if (strategy->num_states() != 0)
    throw std::invalid_argument("fusion engine: the fusion strategy already holds states");
  I.strategy = std::move(strategy);
  I.strategy_who = who_of(I.strategy->label().empty() ? "strategy" : I.strategy->label(),
                          PluginKind::fusion_strategy);
  I.blocks = std::move(blocks);
  I.processors = std::move(processors);

  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const StateBlock* block = I.blocks[b].get();
    if (!block) throw std::invalid_argument("fusion engine: state block #" + std::to_string(b) + " is null");
    BlockSlot slot;
    slot.label = block->label();
    if (slot.label.empty())
      throw std::invalid_argument("fusion engine: state block #" + std::to_string(b) + " has no label");
    for (const BlockSlot& other : I.block_slots)
      if (other.label == slot.label)
        throw std::invalid_argument("fusion engine: duplicate state block label '" + slot.label + "'");
    slot.who = who_of(slot.label, PluginKind::state_block);
    const std::vector<std::string> names = call_plugin(slot.who, [&] { return block->state_names(); });
    if (names.empty()) throw PluginCallError(slot.who + ": the block has no states");
    for (std::size_t i = 0; i < names.size(); ++i)
      if (std::find(names.begin(), names.begin() + i, names[i]) != names.begin() + i)
        throw PluginCallError(slot.who + ": duplicate state name '" + names[i] + "'");
    slot.offset = I.n;
    slot.size = static_cast<int>(names.size());
    const Eigen::MatrixXd P0 = call_plugin(slot.who, [&] { return block->initial_covariance(); });
    require_covariance(slot.who, "initial covariance", P0, slot.size);
    call_plugin(I.strategy_who,
                [&] { I.strategy->add_block(slot.label, Eigen::VectorXd::Zero(slot.size), P0); });
    for (const std::string& name : names) I.state_names.push_back(slot.label + "." + name);
    I.n += slot.size;
    I.block_slots.push_back(std::move(slot));
  }
  I.joint.Phi = Eigen::MatrixXd::Zero(I.n, I.n);
  I.joint.Qd = Eigen::MatrixXd::Zero(I.n, I.n);
  I.block_propagate.resize(I.blocks.size());

  for (std::size_t p = 0; p < I.processors.size(); ++p) {
    const MeasurementProcessor* processor = I.processors[p].get();
    if (!processor)
      throw std::invalid_argument("fusion engine: measurement processor #" + std::to_string(p) + " is null");
    ProcessorSlot slot;
    slot.label = processor->label().empty() ? "processor #" + std::to_string(p) : processor->label();
    slot.who = who_of(slot.label, PluginKind::measurement_processor);
    slot.strategy_who = I.strategy_who + ", update from '" + slot.label + "'";
    const std::vector<std::string> labels = call_plugin(slot.who, [&] { return processor->block_labels(); });
    if (labels.empty())
      throw std::invalid_argument("measurement processor '" + slot.label + "' touches no state block");
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (std::find(labels.begin(), labels.begin() + i, labels[i]) != labels.begin() + i)
        throw std::invalid_argument("measurement processor '" + slot.label + "' names state block '" +
                                    labels[i] + "' twice");
      const auto it = std::find_if(I.block_slots.begin(), I.block_slots.end(),
                                   [&](const BlockSlot& s) { return s.label == labels[i]; });
      if (it == I.block_slots.end())
        throw std::invalid_argument("measurement processor '" + slot.label +
                                    "' names state block '" + labels[i] + "', which does not exist");
      slot.segments.push_back(Segment{it->offset, it->size});
      slot.n_touched += it->size;
    }
    int next = 0;
    slot.identity_routing = true;
    for (const Segment& s : slot.segments) {
      slot.identity_routing = slot.identity_routing && s.joint_offset == next;
      next += s.size;
    }
    slot.identity_routing = slot.identity_routing && next == I.n;
    slot.x_touched = Eigen::VectorXd::Zero(slot.n_touched);
    I.processor_slots.push_back(std::move(slot));
  }
}

int FusionEngine::num_states() const { return impl_->n; }
const std::vector<std::string>& FusionEngine::state_names() const { return impl_->state_names; }
int FusionEngine::block_offset(std::size_t block_index) const {
  return impl_->block_slots.at(block_index).offset;
}
const std::vector<std::shared_ptr<const StateBlock>>& FusionEngine::blocks() const { return impl_->blocks; }
const std::vector<std::shared_ptr<const MeasurementProcessor>>& FusionEngine::processors() const {
  return impl_->processors;
}
FusionStrategy& FusionEngine::strategy() { return *impl_->strategy; }
const FusionStrategy& FusionEngine::strategy() const { return *impl_->strategy; }

std::vector<NoiseTerm> FusionEngine::initial_covariance_terms() const {
  const Impl& I = *impl_;
  std::vector<NoiseTerm> out;
  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const BlockSlot& slot = I.block_slots[b];
    const std::vector<NoiseTerm> terms =
        call_plugin(slot.who, [&] { return I.blocks[b]->initial_covariance_terms(); });
    for (const NoiseTerm& term : terms) {
      require_covariance(slot.who, ("initial covariance term '" + term.source + "'").c_str(), term.Q,
                         slot.size);
      NoiseTerm joint{slot.label + "." + term.source, Eigen::MatrixXd::Zero(I.n, I.n)};
      joint.Q.block(slot.offset, slot.offset, slot.size, slot.size) = term.Q;
      out.push_back(std::move(joint));
    }
  }
  return out;
}

const DiscreteDynamics& FusionEngine::propagate(const NavSolution& reference, double t_from_s,
                                                double t_to_s, bool split_noise) {
  Impl& I = *impl_;
  bool nonlinear = false;
  std::size_t k = 0;  // next joint Qd term
  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const BlockSlot& slot = I.block_slots[b];
    DiscreteDynamics d = call_plugin(slot.who, [&] {
      return I.blocks[b]->generate_dynamics(reference, t_from_s, t_to_s, split_noise);
    });
    if (d.Phi.rows() != slot.size || d.Phi.cols() != slot.size)
      throw PluginCallError(slot.who + ": Phi is " + shape(d.Phi) + ", expected " +
                            std::to_string(slot.size) + " x " + std::to_string(slot.size));
    if (!d.Phi.allFinite()) throw PluginCallError(slot.who + ": Phi has non-finite entries");
    require_covariance(slot.who, "Qd", d.Qd, slot.size);
    I.joint.Phi.block(slot.offset, slot.offset, slot.size, slot.size) = d.Phi;
    I.joint.Qd.block(slot.offset, slot.offset, slot.size, slot.size) = d.Qd;

    if (split_noise) {
      Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(slot.size, slot.size);
      for (const NoiseTerm& term : d.Qd_terms) {
        require_covariance(slot.who, ("Qd term '" + term.source + "'").c_str(), term.Q, slot.size);
        sum += term.Q;
        if (k == I.joint.Qd_terms.size()) {
          I.joint.Qd_terms.push_back(NoiseTerm{{}, Eigen::MatrixXd::Zero(I.n, I.n)});
          I.term_block.push_back(static_cast<int>(b));
        } else if (I.term_block[k] != static_cast<int>(b)) {
          I.joint.Qd_terms[k].Q.setZero();
          I.term_block[k] = static_cast<int>(b);
        }
        I.joint.Qd_terms[k].source = slot.label + "." + term.source;
        I.joint.Qd_terms[k].Q.block(slot.offset, slot.offset, slot.size, slot.size) = term.Q;
        ++k;
      }
      const double tol = 1e-6 * d.Qd.cwiseAbs().maxCoeff() + 1e-300;
      if ((sum - d.Qd).cwiseAbs().maxCoeff() > tol)
        throw PluginCallError(slot.who + ": Qd_terms do not sum to Qd");
    }
    nonlinear = nonlinear || static_cast<bool>(d.propagate);
    I.block_propagate[b] = std::move(d.propagate);
  }
  I.joint.Qd_terms.resize(k);
  I.term_block.resize(k);

  if (nonlinear) {
    auto joint = std::make_shared<JointPropagation>();
    joint->n = I.n;
    for (std::size_t b = 0; b < I.blocks.size(); ++b) {
      const BlockSlot& slot = I.block_slots[b];
      JointPropagation::Piece piece{slot.offset, slot.size, slot.who, std::move(I.block_propagate[b]), {}};
      if (!piece.propagate) piece.Phi = I.joint.Phi.block(slot.offset, slot.offset, slot.size, slot.size);
      joint->pieces.push_back(std::move(piece));
    }
    I.joint.propagate = [joint](const Eigen::VectorXd& x) { return (*joint)(x); };
  } else {
    I.joint.propagate = nullptr;
  }
  call_plugin(I.strategy_who, [&] { I.strategy->propagate(I.joint); });
  return I.joint;
}

std::optional<FusionEngine::Update> FusionEngine::update(std::size_t processor_index,
                                                         const Measurement& measurement,
                                                         const NavSolution& reference) {
  Impl& I = *impl_;
  ProcessorSlot& slot = I.processor_slots.at(processor_index);
  const MeasurementProcessor& processor = *I.processors[processor_index];
  gather(slot.segments, I.strategy->estimate(), slot.x_touched);
  std::optional<MeasurementModel> model = call_plugin(
      slot.who, [&] { return processor.generate_model(measurement, reference, slot.x_touched); });
  if (!model) return std::nullopt;

  const std::string& who = slot.who;
  const Eigen::Index m = model->H.rows();
  if (m == 0) throw PluginCallError(who + ": H has no rows");
  if (model->H.cols() != slot.n_touched)
    throw PluginCallError(who + ": H is " + shape(model->H) + ", expected " + std::to_string(m) +
                          " x " + std::to_string(slot.n_touched) +
                          " (the states of the blocks in block_labels())");
  if (!model->H.allFinite()) throw PluginCallError(who + ": H has non-finite entries");
  require_covariance(who, "R", model->R, m);
  if (model->z.size() != 0 && model->z.size() != m)
    throw PluginCallError(who + ": z has " + std::to_string(model->z.size()) + " entries, H has " +
                          std::to_string(m) + " rows");
  if (model->h.size() != 0 && model->h.size() != m)
    throw PluginCallError(who + ": h has " + std::to_string(model->h.size()) + " entries, H has " +
                          std::to_string(m) + " rows");
  if (model->z.size() != 0 && model->h.size() == 0)
    throw PluginCallError(who + ": z is given but h is empty");
  if (!model->z.allFinite() || !model->h.allFinite())
    throw PluginCallError(who + ": z or h has non-finite entries");

  Update out;
  MeasurementModel& joint = out.joint_model;
  joint.z = std::move(model->z);
  joint.h = std::move(model->h);
  joint.R = std::move(model->R);
  if (slot.identity_routing) {
    joint.H = std::move(model->H);
  } else {
    joint.H = Eigen::MatrixXd::Zero(m, I.n);
    int col = 0;
    for (const Segment& s : slot.segments) {
      joint.H.middleCols(s.joint_offset, s.size) = model->H.middleCols(col, s.size);
      col += s.size;
    }
  }
  if (model->h_of_x) {
    joint.h_of_x = [h_of_x = std::move(model->h_of_x), segments = slot.segments, who,
                    n_touched = slot.n_touched, n = I.n, m](const Eigen::VectorXd& x) {
      if (x.size() != n)
        throw std::invalid_argument("h_of_x: state has " + std::to_string(x.size()) +
                                    " entries, expected " + std::to_string(n));
      Eigen::VectorXd touched(n_touched);
      gather(segments, x, touched);
      Eigen::VectorXd y = call_plugin(who, [&] { return h_of_x(touched); });
      if (y.size() != m)
        throw PluginCallError(who + ": h_of_x returned " + std::to_string(y.size()) +
                              " entries, expected " + std::to_string(m));
      return y;
    };
  }
  out.result = call_plugin(slot.strategy_who, [&] { return I.strategy->update(joint); });
  return out;
}

Eigen::VectorXd FusionEngine::touched_estimate(std::size_t processor_index) const {
  const ProcessorSlot& slot = impl_->processor_slots.at(processor_index);
  Eigen::VectorXd out(slot.n_touched);
  gather(slot.segments, impl_->strategy->estimate(), out);
  return out;
}

}  // namespace pntfuse::runtime
