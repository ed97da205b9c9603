#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <type_traits>

#include <fmt/format.h>

#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/random.hpp"

namespace gs {

namespace {

// The messages between rank 0 and the others. Doubles travel as their bytes, so a cost or a
// candidate arrives bit for bit; every rank is the same build on the same kind of machine.
enum class Request : std::uint8_t { kBatch = 1, kFinish = 2, kFail = 3 };

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  void put_doubles(const double* values, std::size_t count) {
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(double));
  }
  void put_text(const std::string& text) { bytes_ += text; }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof value), sizeof value);
    return value;
  }
  void get_doubles(double* values, std::size_t count) {
    std::memcpy(values, take(count * sizeof(double)), count * sizeof(double));
  }
  std::string rest() {
    std::string text = bytes_.substr(offset_);
    offset_ = bytes_.size();
    return text;
  }

 private:
  const char* take(std::size_t n) {
    if (bytes_.size() - offset_ < n) {
      throw Error(
          fmt::format("distributed evaluation: a truncated message ({} bytes, {} more "
                      "expected at byte {})",
                      bytes_.size(), n, offset_));
    }
    const char* p = bytes_.data() + offset_;
    offset_ += n;
    return p;
  }
  const std::string& bytes_;
  std::size_t offset_ = 0;
};

std::string message_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    // Plugin calls turn these into PluginFailures; one reaching here escaped the engine itself.
    return "a non-standard exception (not derived from std::exception)";
  }
}

}  // namespace

FitnessEvaluator::FitnessEvaluator(const Experiment& experiment, const std::string& controller,
                                   const TrainingSpec& spec, std::size_t threads)
    : spec_(spec), pool_(threads) {
  // Collective: a controller plugin that cannot be created on one rank must stop every rank
  // here, not leave rank 0 waiting for costs that never come.
  distributed::collectively(fmt::format("creating controller '{}' for training", controller), [&] {
    for (const auto& name : spec_.scenarios)
      scenarios_.push_back(&experiment.scenario(name));
    if (!spec_.randomise.empty())
      randomise_scenarios();
    for (std::size_t w = 0; w < pool_.size(); ++w) {
      workers_.push_back(std::make_unique<ClosedLoop>(experiment.plant(), experiment.loop(),
                                                      experiment.integrator(),
                                                      experiment.create_controller(controller)));
      workers_.back()->set_estimator(experiment.create_estimator(controller),
                                     experiment.estimator_measurements());
    }
  });
  failures_.assign(pool_.size(), 0);
  violating_.assign(pool_.size(), 0);
  hard_violating_.assign(pool_.size(), 0);
  constrained_ = std::any_of(scenarios_.begin(), scenarios_.end(),
                             [](const Scenario* s) { return !s->constraints.empty(); });
  open_ = distributed::size() > 1 && leads();
}

FitnessEvaluator::~FitnessEvaluator() {
  // An exception that left rank 0 without finish() or fail(): the other ranks still wait in
  // serve(), and must be let go rather than hang.
  if (open_)
    fail(1);
}

void FitnessEvaluator::randomise_scenarios() {
  // Copies, made once: ClosedLoop draws a scenario's sampled_parameters from each rollout's seed,
  // so an episode of seed derive_seed(training seed, ...) trains on a plant of its own.
  randomised_.reserve(scenarios_.size());
  for (const Scenario*& scenario : scenarios_) {
    Scenario& copy = randomised_.emplace_back(*scenario);
    for (const ParameterDistribution& d : spec_.randomise) {
      std::erase_if(copy.sampled_parameters,
                    [&](const ParameterDistribution& own) { return own.index == d.index; });
      copy.sampled_parameters.push_back(d);
    }
    scenario = &copy;
  }
}

bool FitnessEvaluator::leads() const {
  return distributed::is_root();
}

ParameterSpace FitnessEvaluator::parameter_space() const {
  const PluginPtr<Controller>& controller = workers_.front()->controller_plugin();
  const std::string_view label = controller.site().label();
  ParameterSpace space;
  try {
    const PluginCallScope scope(controller.site(), "parameter_space()");
    space = controller->parameter_space();
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{} failed in parameter_space(): {}", label, e.what()));
  }
  if (space.lower.size() != space.names.size() || space.upper.size() != space.names.size()) {
    throw PluginFailure(fmt::format(
        "{}: parameter_space() has {} names, {} lower and {} upper bounds; expected as many of "
        "each",
        label, space.names.size(), space.lower.size(), space.upper.size()));
  }
  if (space.size() > 0) {
    try {
      check_search_box(SearchBox{space.lower, space.upper}, "parameter_space()");
    } catch (const Error& e) {
      throw PluginFailure(fmt::format("{}: {}", label, e.what()));
    }
  }
  return space;
}

std::size_t FitnessEvaluator::failures() const {
  return std::accumulate(failures_.begin(), failures_.end(), remote_failures_);
}

std::optional<ViolatingEvaluations> FitnessEvaluator::violating() const {
  if (!constrained_)
    return std::nullopt;
  return ViolatingEvaluations{
      std::accumulate(violating_.begin(), violating_.end(), remote_violating_.any),
      std::accumulate(hard_violating_.begin(), hard_violating_.end(), remote_violating_.hard)};
}

double FitnessEvaluator::fitness(ClosedLoop& loop, const Candidate& candidate, std::size_t batch,
                                 std::size_t member, RolloutViolations& violated) {
  const PluginSite& site = loop.controller_plugin().site();
  try {
    const PluginCallScope scope(site, "set_parameters()");
    loop.controller().set_parameters(candidate);
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{} failed in set_parameters(): {}", site.label(), e.what()));
  } catch (...) {
    throw PluginFailure(fmt::format(
        "{} threw a non-standard exception (not derived from std::exception) in set_parameters()",
        site.label()));
  }
  double sum = 0.0;
  for (std::size_t episode = 0; episode < spec_.episodes; ++episode) {
    for (std::size_t s = 0; s < scenarios_.size(); ++s) {
      const std::uint64_t seed = derive_seed(spec_.seed, {batch, member, episode, s});
      const double cost = loop.total_cost(*scenarios_[s], seed, spec_.noise);
      const std::vector<Constraint>& constraints = scenarios_[s]->constraints;
      if (constraints.empty()) {
        sum += cost;
        continue;
      }
      const RolloutViolations rollout = rollout_violations(constraints, loop.violations());
      violated.any = violated.any || rollout.any;
      violated.hard = violated.hard || rollout.hard;
      // Without a penalty the cost is left as it is, bit for bit.
      sum += spec_.constraint_penalty ? cost + constraint_penalty(*spec_.constraint_penalty,
                                                                  constraints, loop.violations())
                                      : cost;
    }
  }
  return sum / static_cast<double>(spec_.episodes);
}

std::size_t FitnessEvaluator::evaluate_slice(const std::vector<Candidate>& candidates,
                                             std::size_t batch, std::size_t first, std::size_t last,
                                             std::vector<double>& costs) {
  const std::size_t failures_before = failures();
  pool_.run(last - first, [&](std::size_t task, std::size_t worker) {
    const std::size_t member = first + task;
    try {
      RolloutViolations violated;
      costs[member] = fitness(*workers_[worker], candidates[member], batch, member, violated);
      violating_[worker] += violated.any ? 1 : 0;
      hard_violating_[worker] += violated.hard ? 1 : 0;
    } catch (const IntegrationError&) {
      // A candidate that drives the plant where the integrator cannot follow is a bad
      // candidate, not a failed run: it gets the failure cost and training goes on.
      costs[member] = spec_.failure_cost;
      ++failures_[worker];
    }
  });
  return failures() - failures_before;
}

std::vector<double> FitnessEvaluator::evaluate(const std::vector<Candidate>& candidates,
                                               std::size_t batch) {
  std::vector<double> costs(candidates.size());
  const int ranks = distributed::size();
  if (ranks == 1) {
    evaluate_slice(candidates, batch, 0, candidates.size(), costs);
    return costs;
  }
  if (!leads()) {
    throw Error("FitnessEvaluator::evaluate called on a rank other than 0 (which serve()s)");
  }

  Writer request;
  request.put(Request::kBatch);
  request.put(static_cast<std::uint64_t>(batch));
  request.put(static_cast<std::uint64_t>(candidates.size()));
  const std::size_t dimension = candidates.empty() ? 0 : candidates.front().size();
  request.put(static_cast<std::uint64_t>(dimension));
  for (const auto& c : candidates) {
    if (c.size() != dimension) {
      throw Error(fmt::format("distributed evaluation: candidates of {} and {} values in batch {}",
                              dimension, c.size(), batch));
    }
    request.put_doubles(c.data(), c.size());
  }
  distributed::broadcast(request.bytes());

  // Rank 0's own slice; its error, if any, waits until the others have answered.
  std::exception_ptr local_error;
  const auto [first, last] = distributed::slice(candidates.size(), 0, ranks);
  try {
    evaluate_slice(candidates, batch, first, last, costs);
  } catch (...) {
    local_error = std::current_exception();
  }
  const std::vector<std::string> replies = distributed::gather(std::string());
  std::string remote_error;
  int remote_status = 0;
  for (int r = 1; r < ranks; ++r) {
    Reader reply(replies[static_cast<std::size_t>(r)]);
    const auto status = reply.get<std::int32_t>();
    if (status != 0) {
      if (remote_error.empty()) {
        remote_error = fmt::format("{}: {}", distributed::describe_rank(r), reply.rest());
        remote_status = status;
      }
      continue;
    }
    remote_failures_ += static_cast<std::size_t>(reply.get<std::uint64_t>());
    remote_violating_.any += static_cast<std::size_t>(reply.get<std::uint64_t>());
    remote_violating_.hard += static_cast<std::size_t>(reply.get<std::uint64_t>());
    const auto [begin, end] = distributed::slice(candidates.size(), r, ranks);
    reply.get_doubles(costs.data() + begin, end - begin);
  }
  if (local_error)
    std::rethrow_exception(local_error);
  if (!remote_error.empty()) {
    if (remote_status == 2)
      throw ConfigError(remote_error);
    throw Error(remote_error);
  }
  return costs;
}

std::string FitnessEvaluator::serve() {
  std::vector<Candidate> candidates;
  std::vector<double> costs;
  for (;;) {
    std::string bytes;
    distributed::broadcast(bytes);
    Reader request(bytes);
    const auto kind = request.get<Request>();
    if (kind == Request::kFinish)
      return request.rest();
    if (kind == Request::kFail) {
      throw distributed::PeerFailure("rank 0 ended the training with an error",
                                     request.get<std::int32_t>());
    }
    const auto batch = static_cast<std::size_t>(request.get<std::uint64_t>());
    const auto count = static_cast<std::size_t>(request.get<std::uint64_t>());
    const auto dimension = static_cast<std::size_t>(request.get<std::uint64_t>());
    candidates.resize(count);
    for (auto& c : candidates) {
      c.resize(dimension);
      request.get_doubles(c.data(), dimension);
    }
    costs.assign(count, 0.0);
    const auto [first, last] = distributed::slice(count, distributed::rank(), distributed::size());
    Writer reply;
    try {
      const std::optional<ViolatingEvaluations> before = violating();
      const std::size_t failed = evaluate_slice(candidates, batch, first, last, costs);
      const std::optional<ViolatingEvaluations> after = violating();
      Writer ok;
      ok.put(std::int32_t{0});
      ok.put(static_cast<std::uint64_t>(failed));
      ok.put(static_cast<std::uint64_t>(after ? after->any - before->any : 0));
      ok.put(static_cast<std::uint64_t>(after ? after->hard - before->hard : 0));
      ok.put_doubles(costs.data() + first, last - first);
      reply = std::move(ok);
    } catch (...) {
      // Reported to rank 0, which fails the run; this rank then receives kFail.
      reply.put(static_cast<std::int32_t>(distributed::exit_status(std::current_exception())));
      reply.put_text(message_of(std::current_exception()));
    }
    distributed::gather(reply.bytes());
  }
}

void FitnessEvaluator::finish(const std::string& result) {
  if (!open_)
    return;
  open_ = false;
  Writer request;
  request.put(Request::kFinish);
  request.put_text(result);
  distributed::broadcast(request.bytes());
}

void FitnessEvaluator::fail(int status) {
  if (!open_)
    return;
  open_ = false;
  Writer request;
  request.put(Request::kFail);
  request.put(static_cast<std::int32_t>(status));
  distributed::broadcast(request.bytes());
  distributed::note_peers_informed();
}

double FitnessEvaluator::evaluate_one(const Candidate& candidate, std::size_t batch,
                                      std::size_t member) {
  RolloutViolations ignored;
  return fitness(*workers_.front(), candidate, batch, member, ignored);
}

}  // namespace gs
