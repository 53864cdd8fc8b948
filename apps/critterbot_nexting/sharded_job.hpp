#pragma once
// critterbot_nexting --gvfs N: a wide Horde (nexting/critterbot/wide_horde.hpp) of N GVFs, sharded over
// the ranks of `mpirun -np K` (one rank without mpirun). Rank 0 reads the source, writes the run folder
// and draws the progress; every rank learns its own shard (nexting::distributed::sharded_pipeline).
// Every piece of work that can fail is agreed on by all ranks (agreement.hpp): an error stops every rank
// alike, rank 0 reports it once, and no rank is left waiting in a collective for one that threw.
//
// The run folder, gathered at rank 0: run.json, sensors.npy and actions.npy as in one process;
// predictions.npy with the sensor GVFs at every timescale, one row every --record-every steps (the only
// per-step gather); weights.npy, P × n float32 gathered in blocks, unless --no-weights;
// step_times_us.npy, summary.txt and manifest.json (with each rank's communication).
//
// Checkpoints (--checkpoint-every): each rank writes its shard to checkpoint-rank<R>-step<T>.ckpt, then
// rank 0 writes checkpoint.ckpt, which names T, the ranks and their GVF ranges; only then are the older
// shard files removed. A kill at any moment leaves a checkpoint.ckpt whose shard files are all there.
// The run folder must be at the same path on every rank (a shared file system across machines).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/wide_horde.hpp>
#include <nexting/distributed/agreement.hpp>
#include <nexting/distributed/sharded_pipeline.hpp>
#include <nexting/io/npy.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "main_job.hpp"

namespace critterbot_nexting {

namespace nd = nexting::distributed;

/// An error that every rank knows: rank 0 reports it, the others stop quietly.
class agreed_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `part` on every rank of comm; where it threw on any, every rank throws agreed_error with the
/// message of the lowest (named, where others went on).
template <class F>
void on_all_ranks(MPI_Comm comm, F&& part) {
  const nd::outcome o = nd::run_and_agree(comm, part);
  if (o) return;
  int ranks = 1;
  nd::check_mpi(MPI_Comm_size(comm, &ranks), "MPI_Comm_size");
  throw agreed_error(o.failures < ranks ? "rank " + std::to_string(o.lowest) + ": " + o.message : o.message);
}

/// A shard's checkpoint file: rank `rank`'s state after `steps` steps.
inline std::string shard_file_name(int rank, std::uint64_t steps) {
  return "checkpoint-rank" + std::to_string(rank) + "-step" + std::to_string(steps) + ".ckpt";
}

/// checkpoint.ckpt's section "shards": what a sharded run was, to be resumed as it was.
struct shards_record {
  std::uint64_t ranks = 0, gvfs = 0, steps_done = 0, threads = 1;
  std::int64_t record_every = 10;
  bool weights = true;
  std::vector<nd::gvf_range> ranges;

  std::string encode() const {
    nexting::io::byte_writer out;
    for (std::uint64_t v : {ranks, gvfs, steps_done, threads}) out.put(v);
    out.put(record_every);
    out.put<std::uint8_t>(weights);
    for (const auto& r : ranges) {
      out.put<std::uint64_t>(r.first);
      out.put<std::uint64_t>(r.last);
    }
    return std::move(out.bytes());
  }
  static shards_record decode(const std::string& bytes) {
    nexting::io::byte_reader in(bytes, "checkpoint section 'shards'");
    shards_record s;
    s.ranks = in.get<std::uint64_t>("the ranks");
    s.gvfs = in.get<std::uint64_t>("the GVFs");
    s.steps_done = in.get<std::uint64_t>("the steps done");
    s.threads = in.get<std::uint64_t>("the threads");
    s.record_every = in.get<std::int64_t>("the recording interval");
    s.weights = in.get<std::uint8_t>("the weights flag") != 0;
    nexting::require(s.ranks >= 1 && s.ranks <= 1000000 && s.gvfs >= s.ranks && s.record_every >= 1 &&
                         s.threads >= 1 && s.threads <= 256,
                     "checkpoint section 'shards' is inconsistent (", s.ranks, " ranks, ", s.gvfs, " GVFs)");
    for (std::uint64_t r = 0; r < s.ranks; ++r) {
      const auto first = in.get<std::uint64_t>("a range"), last = in.get<std::uint64_t>("a range");
      s.ranges.push_back({first, last});
    }
    in.finish();
    return s;
  }
};

/// The run's options with a sharded checkpoint's (its source and precision, its Horde and recording);
/// throws naming both counts unless this job has the ranks the run was saved with.
inline options resumed_sharded_options(const options& given, const nexting::io::checkpoint& c, int ranks) {
  nexting::require(c.has(shards_section), "--resume: ", given.resume, " holds a run of the paper's Horde, not a "
                   "sharded one: resume it without mpirun");
  const shards_record s = shards_record::decode(c.section(shards_section));
  nexting::require(s.ranks == static_cast<std::uint64_t>(ranks), "--resume: the run in ", given.resume, " was saved by ",
                   s.ranks, " ranks, and each rank's shard is its own file: resume it with mpirun -np ", s.ranks,
                   " (this job has ", ranks, ")");
  options o = resumed_options(given, c);
  o.gvfs = s.gvfs;
  o.record_every = static_cast<long>(s.record_every);
  o.weights = s.weights;
  if (!given.threads_given) o.threads = s.threads;
  return o;
}

template <class Scalar>
class sharded_job {
 public:
  using local_pipeline = cb::nexting_pipeline<Scalar>;

  sharded_job(MPI_Comm comm, options o) : comm_(comm), opt_(std::move(o)) {
    nd::check_mpi(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    nd::check_mpi(MPI_Comm_size(comm_, &ranks_), "MPI_Comm_size");
    MPI_Comm node;  // the ranks that share this machine's memory
    nd::check_mpi(MPI_Comm_split_type(comm_, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node), "MPI_Comm_split_type");
    nd::check_mpi(MPI_Comm_size(node, &ranks_here_), "MPI_Comm_size");
    MPI_Comm_free(&node);
  }

  /// The whole run: open it (fresh or resumed), learn, finish. Returns the exit status.
  int run(const nexting::io::checkpoint* resume, run_identity identity, const main_hooks& hooks) {
    stop_signals signals;
    open(resume, std::move(identity));
    if (finished_) return 0;  // a finished run, resumed: nothing to do, nothing changed
    const double wall = learn(hooks);
    const int stopped_all = stop_signal_of_all();
    const bool all_steps = static_cast<long>(step_us_.size()) == steps_;
    const int stopped_by = all_steps ? 0 : stopped_all;  // a signal in the last step is one after it
    {
      const deferred_signals saving;  // until the run folder is whole, a signal waits (main_job.hpp's run)
      // A run that ends leaves a checkpoint of its end wherever --resume can go on from it.
      const bool checkpointed = resume != nullptr || opt_.checkpoint_every > 0;
      if (resumable_ && (stopped_by != 0 || checkpointed) && checkpointed_at_ != static_cast<long>(step_us_.size()))
        save_checkpoint();
      finish(wall, stopped_by);
    }
    const int late = all_steps ? std::max(stopped_all, stop_signal_of_all()) : 0;  // after the last step
    signals.restore();
    if (late != 0) {
      if (rank_ == 0)
        std::fprintf(stderr, "\ncritterbot_nexting: stopped by %s after the last step: the run is complete and its "
                     "folder whole\n", late == SIGINT ? "SIGINT" : "SIGTERM");
      return 128 + late;
    }
    if (stopped_by == 0) return 0;
    if (rank_ == 0 && resumable_)
      std::fprintf(stderr, "\ncritterbot_nexting: stopped by %s after %zu of %ld steps; the run folder is whole and its "
                           "manifest says 'interrupted'.\nTo go on: mpirun -np %d critterbot_nexting --resume %s\n",
                   stopped_by == SIGINT ? "SIGINT" : "SIGTERM", step_us_.size(), steps_, ranks_, folder_.string().c_str());
    else if (rank_ == 0)
      std::fprintf(stderr, "\ncritterbot_nexting: stopped by %s after %zu of %ld steps; the run folder is whole and its "
                           "manifest says 'interrupted'. It cannot be resumed: its log was read from a pipe\n",
                   stopped_by == SIGINT ? "SIGINT" : "SIGTERM", step_us_.size(), steps_);
    return 128 + stopped_by;
  }

 private:
  // --- Opening ------------------------------------------------------------------------------------------

  void open(const nexting::io::checkpoint* resume, run_identity identity) {
    std::uint64_t steps_done = 0;
    on_all_ranks(comm_, [&] {  // the Horde and this rank's shard
      const nexting::tile_coder coder = cb::make_tile_coder(opt_.seed, opt_.ranges.empty() ? cb::sensor_ranges() : opt_.ranges);
      const std::size_t timescales = cb::wide_timescales_for(opt_.gvfs, coder.dimension());
      nexting::require(static_cast<std::size_t>(ranks_) <= opt_.gvfs, "--gvfs ", opt_.gvfs, " is fewer GVFs than the ",
                       ranks_, " ranks: each rank needs one at least");
      require_memory(opt_.gvfs, coder.dimension());  // before the Horde's description, which is P questions
      const cb::nexting_horde whole = cb::make_wide_horde(timescales, opt_.gvfs, coder.dimension());
      gammas_ = cb::wide_gammas(timescales);
      for (std::size_t k = 0; k < timescales; ++k)
        for (std::size_t s = 0; s < cb::sensor_count; ++s)
          if (k * (cb::sensor_count + coder.dimension()) + s < whole.size())
            recorded_.push_back(k * (cb::sensor_count + coder.dimension()) + s);
      const auto make = [&](cb::nexting_horde shard) {
        local_pipeline p(coder, std::move(shard), cb::paper_td_lambda());
        p.learner().set_threads(opt_.threads);
        return p;
      };
      horde_.emplace(comm_, whole, make);
      layout_text_ = experiment_identity(opt_, coder, {}, whole.size()) + " wide";
      if (resume) {  // each rank's shard is read and checked before rank 0 touches the run folder
        steps_done = shards_record::decode(resume->section(shards_section)).steps_done;
        const std::string path = (std::filesystem::path(opt_.resume) / shard_file_name(rank_, steps_done)).string();
        nexting::require(std::filesystem::exists(path), "--resume: ", path, " is missing: checkpoint.ckpt names rank ",
                         rank_, "'s shard after ", steps_done, " steps; nothing was changed");
        shard_.emplace(nexting::io::checkpoint::load(path));
        shard_->require_header(shard_layout());
        nexting::require(shard_->section("run id") == identity.run_id, "--resume: ", path, " belongs to another run");
      }
    });
    on_all_ranks(comm_, [&] {  // rank 0: the source, the run folder and its files
      if (rank_ != 0) return;
      open_source();
      nexting::require(static_cast<long>(steps_done) <= steps_, "--resume: the run has done ", steps_done,
                       " steps already, more than --steps ", steps_, ": a resume never shortens a run; nothing was changed");
      if (resume && finished_already(opt_.resume, static_cast<long>(steps_done), steps_,
                                     {opt_.weights ? "weights.npy" : "step_times_us.npy", "step_times_us.npy",
                                      "summary.txt"}, input_->remaining() < 0 || steps_ < input_->remaining())) {
        finished_ = true;
        return;
      }
      const std::string log_fnv1a = opt_.log.empty() ? "" : static_cast<const log_source&>(*input_).content_fnv1a();
      identity_ = resume ? std::move(identity) : new_run_identity(opt_, log_fnv1a);
      nexting::require(!resume || log_fnv1a == identity_.log_fnv1a, "--resume: the log ", opt_.log,
                       " changed while it was read; nothing was changed");
      open_folder(resume, steps_done);
    });
    share_from_rank0();
    if (finished_) return;
    if (resume) {
      restore(*resume, steps_done);
      return;
    }
    on_all_ranks(comm_, [&] {  // rank 0: the first observation
      if (rank_ != 0) return;
      nexting::require(input_->next(raw_, action_), input_->describe(), ": no first observation");
      missing_.apply(raw_, 0);
    });
    collective([&] { horde_->start(raw_); });
    record_predictions();
    on_all_ranks(comm_, [&] {
      if (rank_ != 0) return;
      widen_seen(seen_lo_, seen_hi_, raw_);
      sensor_file_.append(raw_.data());
      prediction_file_.append(row_.data());
      announce(nullptr);
    });
  }

  /// Throws, before anything large is made, where the weights of the ranks on this machine would not fit
  /// in its memory.
  void require_memory(std::size_t gvfs, std::size_t n) const {
    const int here = ranks_here_;
    const double per_rank = static_cast<double>(gvfs) / ranks_ * static_cast<double>(n) * sizeof(Scalar) / 1e9;
    const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE)) / 1e9;
    nexting::require(per_rank * here < memory, "--gvfs ", gvfs, " over ", ranks_, " rank", ranks_ == 1 ? "" : "s",
                     " needs ", per_rank, " GB of weights a rank, ", per_rank * here, " GB for the ", here,
                     " on this machine, which has ", memory, " GB: use more machines, or fewer GVFs");
  }

  /// Rank 0's source and the steps to run.
  void open_source() {
    if (opt_.log.empty())
      input_ = std::make_unique<simulator_source>(opt_.seed);
    else {
      require_rereadable_log(opt_);
      input_ = std::make_unique<log_source>(opt_.log, opt_.skip_malformed, opt_.hold_long_gaps,
                                            [] { return stop_signal != 0; });
    }
    resumable_ = input_->resumable();
    nexting::require(opt_.checkpoint_every == 0 || resumable_, "--checkpoint-every: ", input_->describe(),
                     ": a run that cannot be resumed has no use for checkpoints");
    steps_ = opt_.steps;
    if (input_->remaining() >= 0) {
      if (!opt_.steps_given || input_->remaining() < steps_) steps_ = input_->remaining();
      nexting::require(steps_ > 0, opt_.log, ": the log has no step to learn from");
    }
  }

  /// Rank 0's run folder: made, or checked and cut back to the resumed checkpoint's rows.
  void open_folder(const nexting::io::checkpoint* resume, std::uint64_t steps_done) {
    const std::size_t rows[3] = {steps_done + 1, steps_done, steps_done / static_cast<std::size_t>(opt_.record_every) + 1};
    const std::size_t widths[3] = {cb::sensor_count, 3, recorded_.size()};
    folder_ = prepare_run_folder(opt_, identity_, resume,
                                 {{row_file_names[0], widths[0], rows[0], false},
                                  {row_file_names[1], widths[1], rows[1], false},
                                  {row_file_names[2], widths[2], rows[2], true}},
                                 lock_);
    const auto open = [&](auto element, std::size_t k) {
      using writer = nexting::io::npy_row_writer<decltype(element)>;
      const std::string path = (folder_ / row_file_names[k]).string();
      return resume ? writer(path, widths[k], rows[k]) : writer(path, widths[k]);
    };
    sensor_file_ = open(double{}, 0);
    action_file_ = open(double{}, 1);
    prediction_file_ = open(float{}, 2);
    if (resume) take_over_resumed_folder(folder_);
    folder_id_ = folder_identity::of(folder_);
  }

  /// What only rank 0 knew (the steps, the folder, the run id) to every rank.
  void share_from_rank0() {
    long steps = steps_;
    nd::check_mpi(MPI_Bcast(&steps, 1, MPI_LONG, 0, comm_), "MPI_Bcast (steps)");
    steps_ = steps;
    int flags[2] = {resumable_, finished_};
    nd::check_mpi(MPI_Bcast(flags, 2, MPI_INT, 0, comm_), "MPI_Bcast (resumable, finished)");
    resumable_ = flags[0] != 0;
    finished_ = flags[1] != 0;
    std::string folder = folder_.string();
    nd::broadcast_text(comm_, 0, folder);
    folder_ = folder;
    nd::broadcast_text(comm_, 0, identity_.run_id);
  }

  /// Every rank's shard, and rank 0's run state, from the checkpoint of steps_done steps.
  void restore(const nexting::io::checkpoint& resume, std::uint64_t steps_done) {
    on_all_ranks(comm_, [&] {
      horde_->local().restore_state(shard_->section("pipeline"));
      shard_.reset();
      remove_other_shard_files(steps_done);  // left by a kill during a save
    });
    on_all_ranks(comm_, [&] {
      if (rank_ != 0) return;
      const run_state state = run_state::decode(resume.section("run"));
      nexting::require(state.steps_done == steps_done, "checkpoint.ckpt is inconsistent: its sections 'run' and '",
                       shards_section, "' name different steps");
      input_->restore_state(resume.section("source"));
      missing_.restore(Eigen::Map<const Eigen::VectorXd>(state.last_reading.data(),
                                                         static_cast<Eigen::Index>(state.last_reading.size())),
                       state.held);
      step_us_ = state.step_us;
      overruns_ = static_cast<long>(state.overruns);
      seen_lo_ = state.seen_lo;
      seen_hi_ = state.seen_hi;
      announce(&steps_done);
    });
    long done = static_cast<long>(steps_done);
    nd::check_mpi(MPI_Bcast(&done, 1, MPI_LONG, 0, comm_), "MPI_Bcast (steps done)");
    if (rank_ != 0) step_us_.resize(static_cast<std::size_t>(done));  // the loop counts from here on every rank
    checkpointed_at_ = done;
  }

  void announce(const std::uint64_t* resumed_after) {
    const auto& coder = horde_->local().coder();
    std::printf("critterbot_nexting %s: %s, %ld steps (%s of robot time)%s\n", NEXTING_VERSION_STRING,
                input_->describe().c_str(), steps_, format_duration(steps_ * 0.1).c_str(),
                opt_.realtime ? ", paced at 10 Hz" : "");
    std::printf("  wide Horde: %zu GVFs (%zu sensors and %zu features at %zu timescales) sharded over %d rank%s, "
                "%zu thread%s each; %s\n  n = %zu features, %zu active; run folder %s\n",
                horde_->size(), cb::sensor_count, coder.dimension(), gammas_.size(), ranks_, ranks_ == 1 ? "" : "s",
                opt_.threads, opt_.threads == 1 ? "" : "s", opt_.use_double ? "double" : "float", coder.dimension(),
                coder.active_count(), folder_.string().c_str());
    if (resumed_after)
      std::printf("  resumed from %s after %llu steps\n", (folder_ / checkpoint_file_name).string().c_str(),
                  static_cast<unsigned long long>(*resumed_after));
    if (opt_.analyze) std::printf("  (no evaluation: the paper's evaluation is of the paper's Horde)\n");
    std::fflush(stdout);
  }

  // --- Learning -----------------------------------------------------------------------------------------

  /// A collective call of the sharded pipeline: its errors are every rank's (agreed in the pipeline).
  template <class F>
  void collective(F&& call) {
    try {
      call();
    } catch (const std::exception& e) {
      throw agreed_error(e.what());
    }
  }

  /// The recorded GVFs' predictions to rank 0's row (row_), as float.
  void record_predictions() {
    collective([&] { horde_->gather_predictions(recorded_, gathered_); });
    if (rank_ != 0) return;
    row_.resize(recorded_.size());
    for (std::size_t k = 0; k < recorded_.size(); ++k) row_[k] = static_cast<float>(gathered_[static_cast<Eigen::Index>(k)]);
  }

  /// Rank 0's rows of the step just taken (t + 1 steps done).
  void write_rows(long done) {
    widen_seen(seen_lo_, seen_hi_, raw_);
    sensor_file_.append(raw_.data());
    action_file_.append(action_.data());
    if (done % opt_.record_every == 0) prediction_file_.append(row_.data());
  }

  /// Before each step, every rank learns from one reduction whether to take it: whether rank 0 wrote the
  /// last step's rows and read x_{t+1} (else its error, to all), and whether a signal asked any rank to stop.
  struct go_on {
    bool step = false, stop_after = false;
  };
  go_on next_step(long done, bool rows_pending) {
    int mine[3] = {0, stop_signal != 0, 0};  // failed, stop asked, have an observation
    std::string error;
    if (rank_ == 0) {
      try {
        if (rows_pending) write_rows(done);
        if (stop_signal == 0 && input_->next(raw_, action_)) {
          missing_.apply(raw_, static_cast<std::uint64_t>(done + 1));
          mine[2] = 1;
        }
      } catch (const std::exception& e) {
        mine[0] = 1;
        error = e.what();
      }
    }
    int all[3] = {0, 0, 0};
    const auto start = clock_type::now();
    nd::check_mpi(MPI_Allreduce(mine, all, 3, MPI_INT, MPI_MAX, comm_), "MPI_Allreduce (step control)");
    control_seconds_ += std::chrono::duration<double>(clock_type::now() - start).count();
    if (all[0]) {
      nd::broadcast_text(comm_, 0, error);
      throw agreed_error(error);
    }
    return {all[2] != 0, all[1] != 0};
  }

  /// The step loop, until the steps are done or a signal asks any rank to stop. Returns the wall time.
  double learn(const main_hooks& hooks) {
    progress_bar bar(steps_, opt_.progress && rank_ == 0, hooks.progress);
    const auto start = clock_type::now();
    bool rows_pending = false;
    for (long t = static_cast<long>(step_us_.size()); t < steps_; ++t) {
      const go_on next = next_step(t, rows_pending);
      rows_pending = false;
      if (!next.step) break;
      const auto before = clock_type::now();
      collective([&] { horde_->step(raw_); });
      step_us_.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(clock_type::now() - before).count()));
      if ((t + 1) % opt_.record_every == 0) record_predictions();
      rows_pending = true;
      if (rank_ == 0) bar.update(t + 1);
      if (opt_.checkpoint_every > 0 && ((t + 1) % opt_.checkpoint_every == 0 || t + 1 == steps_)) {
        save_checkpoint();  // writes the pending rows first
        rows_pending = false;
      }
      if (next.stop_after) break;
      if (opt_.realtime && rank_ == 0) {
        const auto deadline = start + std::chrono::milliseconds(100) * (t + 1);
        if (clock_type::now() > deadline) ++overruns_;
        std::this_thread::sleep_until(deadline);
      }
    }
    if (rows_pending) on_all_ranks(comm_, [&] { if (rank_ == 0) write_rows(static_cast<long>(step_us_.size())); });
    return std::chrono::duration<double>(clock_type::now() - start).count();
  }

  /// Whether a signal stopped any rank: SIGINT or SIGTERM, the same on all (0: none).
  int stop_signal_of_all() {
    int mine = stop_signal, all = 0;
    nd::check_mpi(MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MAX, comm_), "MPI_Allreduce (signals)");
    return all;
  }

  // --- Checkpoints --------------------------------------------------------------------------------------

  nexting::io::checkpoint_header shard_layout() const {
    const nd::gvf_range mine = horde_->range();
    const std::string text = layout_text_ + " rank " + std::to_string(rank_) + " of " + std::to_string(ranks_) +
                             " GVFs " + std::to_string(mine.first) + "-" + std::to_string(mine.last);
    return {nexting::io::checkpoint_format_version, sizeof(Scalar), mine.size(),
            horde_->local().coder().dimension(), nexting::io::fnv1a(text)};
  }

  /// Removes this rank's shard files (and their temporaries) other than those of `steps` steps.
  void remove_other_shard_files(std::uint64_t steps) {
    const std::string prefix = "checkpoint-rank" + std::to_string(rank_) + "-step", keep = shard_file_name(rank_, steps);
    for (const auto& entry : std::filesystem::directory_iterator(folder_)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind(prefix, 0) == 0 && name != keep) std::filesystem::remove(entry.path());
    }
  }

  /// Every rank's shard, then rank 0's checkpoint.ckpt that names them, then the older shards removed.
  void save_checkpoint() {
    const auto done = static_cast<std::uint64_t>(step_us_.size());
    on_all_ranks(comm_, [&] {
      if (rank_ == 0) {
        if (sensor_file_.rows() == done) write_rows(static_cast<long>(done));  // the step's rows first
        sensor_file_.flush();
        action_file_.flush();
        prediction_file_.flush();
      }
      nexting::io::checkpoint shard(shard_layout());
      shard.set("run id", identity_.run_id);
      shard.set("pipeline", horde_->local().save_state());
      shard.save((folder_ / shard_file_name(rank_, done)).string());
    });
    on_all_ranks(comm_, [&] {
      if (rank_ != 0) return;
      shards_record s;
      s.ranks = static_cast<std::uint64_t>(ranks_);
      s.gvfs = horde_->size();
      s.steps_done = done;
      s.threads = opt_.threads;
      s.record_every = opt_.record_every;
      s.weights = opt_.weights;
      s.ranges = horde_->ranges();
      run_state state;
      state.steps_done = done;
      state.last_reading.assign(missing_.last().data(), missing_.last().data() + missing_.last().size());
      state.held = missing_.held_counts();
      state.seen_lo = seen_lo_;
      state.seen_hi = seen_hi_;
      state.overruns = static_cast<std::uint64_t>(overruns_);
      state.step_us = step_us_;
      state.light.assign(done + 1, 0.0);  // the paper's light tracker is not part of a wide run
      nexting::io::byte_writer files;
      const auto file = [&](const char* name, std::uint64_t rows, std::uint64_t hash) {
        files.put_string(name);
        files.put(rows);
        files.put(hash);
      };
      file(row_file_names[0], sensor_file_.rows(), sensor_file_.content_hash());
      file(row_file_names[1], action_file_.rows(), action_file_.content_hash());
      file(row_file_names[2], prediction_file_.rows(), prediction_file_.content_hash());
      folder_id_.require_at(folder_);
      nexting::io::checkpoint c({nexting::io::checkpoint_format_version, sizeof(Scalar), horde_->size(),
                                 horde_->local().coder().dimension(), nexting::io::fnv1a(layout_text_)});
      c.set("identity", identity_.encode());
      c.set("files", std::move(files.bytes()));
      c.set("options", encode_options(opt_));
      c.set(shards_section, s.encode());
      c.set("source", input_->save_state());
      c.set("run", state.encode());
      c.set(checkpoint_every_section, encode_checkpoint_every(opt_));
      c.save((folder_ / checkpoint_file_name).string());
    });
    on_all_ranks(comm_, [&] { remove_other_shard_files(done); });
    checkpointed_at_ = static_cast<long>(done);
  }

  // --- Finishing ----------------------------------------------------------------------------------------

  /// The row files closed, the weights gathered in blocks of about 64 MB, the step times, the summary and
  /// the manifest (last).
  void finish(double wall, int stopped_by) {
    on_all_ranks(comm_, [&] {
      if (rank_ != 0) return;
      sensor_file_.finish();
      action_file_.finish();
      prediction_file_.finish();
    });
    const communication c = gather_communication();  // of the step loop: before the weights' gathers
    if (opt_.weights) write_weights();
    on_all_ranks(comm_, [&] {
      if (rank_ != 0) return;
      nexting::io::write_npy((folder_ / "step_times_us.npy").string(), step_us_, {step_us_.size()});
      const std::string text = summary_text(wall, stopped_by, c);
      folder_id_.require_at(folder_);
      write_file_atomically(folder_ / "summary.txt", text);
      write_manifest(wall, stopped_by, c);
      std::fputs(text.c_str(), stdout);
    });
  }

  void write_weights() {
    const std::size_t n = horde_->local().coder().dimension();
    const std::size_t block = std::max<std::size_t>(1, (std::size_t{64} << 20) / (n * sizeof(Scalar)));
    std::optional<nexting::io::npy_row_writer<float>> file;
    std::string error;  // rank 0's first write error: it still takes part in every gather
    if (rank_ == 0) {
      try {
        file.emplace((folder_ / "weights.npy").string(), n);
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;
    std::vector<float> row(n);
    for (std::size_t first = 0; first < horde_->size(); first += block) {
      const std::size_t last = std::min(horde_->size(), first + block);
      collective([&] { horde_->gather_weights(first, last, rows); });
      if (rank_ != 0 || !error.empty()) continue;
      try {
        for (Eigen::Index i = 0; i < rows.rows(); ++i) {
          for (std::size_t k = 0; k < n; ++k) row[k] = static_cast<float>(rows(i, static_cast<Eigen::Index>(k)));
          file->append(row.data());
        }
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    on_all_ranks(comm_, [&] {
      if (!error.empty()) throw std::runtime_error(error);
      if (rank_ == 0) file->finish();
    });
  }

  /// Each rank's communication and memory, at rank 0.
  struct communication {
    std::vector<nd::communication_counts> counts;
    std::vector<double> control_seconds, peak_rss_mb;
  };
  communication gather_communication() {
    const nd::communication_counts& own = horde_->counts();
    const double mine[9] = {static_cast<double>(own.broadcasts), static_cast<double>(own.broadcast_bytes),
                            static_cast<double>(own.gathers),    static_cast<double>(own.gather_bytes),
                            own.broadcast_seconds,               own.agreement_seconds,
                            own.gather_seconds,                  control_seconds_,
                            peak_rss_mb()};
    std::vector<double> all(rank_ == 0 ? 9 * static_cast<std::size_t>(ranks_) : 0);
    nd::check_mpi(MPI_Gather(mine, 9, MPI_DOUBLE, all.data(), 9, MPI_DOUBLE, 0, comm_), "MPI_Gather (counts)");
    communication c;
    for (std::size_t r = 0; r < all.size() / 9; ++r) {
      const double* v = all.data() + 9 * r;
      nd::communication_counts k;
      k.broadcasts = static_cast<std::uint64_t>(v[0]);
      k.broadcast_bytes = static_cast<std::uint64_t>(v[1]);
      k.gathers = static_cast<std::uint64_t>(v[2]);
      k.gather_bytes = static_cast<std::uint64_t>(v[3]);
      k.broadcast_seconds = v[4];
      k.agreement_seconds = v[5];
      k.gather_seconds = v[6];
      c.counts.push_back(k);
      c.control_seconds.push_back(v[7]);
      c.peak_rss_mb.push_back(v[8]);
    }
    return c;
  }

  run_summary step_summary(double wall, int stopped_by) const {
    run_summary s;
    if (stopped_by != 0) s.interrupted_by = stopped_by == SIGINT ? "SIGINT" : "SIGTERM";
    s.resumable = resumable_ && checkpointed_at_ == static_cast<long>(step_us_.size());  // a checkpoint of its end
    s.steps = static_cast<long>(step_us_.size());
    s.wall_seconds = wall;
    s.step_us = step_us_;
    s.realtime = opt_.realtime;
    s.overruns = overruns_;
    return s;
  }

  std::string summary_text(double wall, int stopped_by, const communication& c) const {
    const run_summary s = step_summary(wall, stopped_by);
    std::ostringstream out;
    char line[320];
    out << "\nSummary (" << horde_->size() << " GVFs over " << ranks_ << " rank" << (ranks_ == 1 ? "" : "s") << ")\n";
    std::snprintf(line, sizeof line, "  steps          %ld (%s of robot time) in %s of wall time\n", s.steps,
                  format_duration(s.steps * 0.1).c_str(), format_duration(wall).c_str());
    out << line;
    std::snprintf(line, sizeof line, "  step time      mean %.0f us, p50 %.0f us, p99 %.0f us, max %.0f us (rank 0, with "
                  "the broadcast and the agreement)\n", s.step_mean(), s.step_quantile(0.5), s.step_quantile(0.99),
                  s.step_quantile(1.0));
    out << line;
    if (opt_.realtime) {
      std::snprintf(line, sizeof line, "  10 Hz budget   p50 uses %.1f%% of the 100 ms cycle; %ld overruns\n",
                    s.step_quantile(0.5) / 1000.0, overruns_);
      out << line;
    }
    const double steps = std::max(1.0, static_cast<double>(s.steps));
    const nd::communication_counts& zero = c.counts[0];
    std::snprintf(line, sizeof line, "  communication  %.0f B broadcast per step (%.1f us); step control %.1f us, "
                  "agreement %.1f us; gathers %.0f B per recorded row (%.1f us)\n",
                  static_cast<double>(zero.broadcast_bytes) / std::max<double>(1, static_cast<double>(zero.broadcasts)),
                  1e6 * zero.broadcast_seconds / steps, 1e6 * c.control_seconds[0] / steps,
                  1e6 * zero.agreement_seconds / steps,
                  [&] {
                    double bytes = 0;
                    for (const auto& k : c.counts) bytes += static_cast<double>(k.gather_bytes);
                    return bytes / std::max<double>(1, static_cast<double>(zero.gathers));
                  }(),
                  1e6 * zero.gather_seconds / std::max<double>(1, static_cast<double>(zero.gathers)));
    out << line;
    out << "  peak memory   ";
    for (std::size_t r = 0; r < c.peak_rss_mb.size(); ++r) {
      std::snprintf(line, sizeof line, " rank %zu %.0f MB%s", r, c.peak_rss_mb[r], r + 1 < c.peak_rss_mb.size() ? "," : "");
      out << line;
    }
    out << " (resident)\n";
    if (stopped_by != 0)
      out << "  interrupted    by " << (stopped_by == SIGINT ? "SIGINT" : "SIGTERM")
          << (resumable_ ? ": resume with --resume\n" : " (its log was read from a pipe: it cannot be resumed)\n");
    out << "  run folder     " << folder_.string() << "\n";
    return out.str();
  }

  void write_manifest(double wall, int stopped_by, const communication& c) const {
    using json = nlohmann::ordered_json;
    const run_summary s = step_summary(wall, stopped_by);
    const auto& coder = horde_->local().coder();
    json j;
    j["program"] = "critterbot_nexting";
    j["nexting_version"] = NEXTING_VERSION_STRING;
    put_run_fields(j, opt_, identity_, input_->describe(), s, sizeof(Scalar), coder);
    j["horde"] = "wide";
    j["gvf_count"] = horde_->size();
    j["ranks"] = ranks_;
    json ranges = json::array();
    for (const auto& r : horde_->ranges()) ranges.push_back({r.first, r.last});
    j["shard_ranges"] = ranges;
    j["threads_per_rank"] = opt_.threads;
    j["parameters"] = {{"alpha", horde_->local().learner().params().alpha},
                       {"lambda", cb::paper_lambda},
                       {"gammas", gammas_},
                       {"theta0", 0}};
    j["gvf_order"] = "GVF k*(53+n)+s predicts sensor s at gammas[k]; GVF k*(53+n)+53+f predicts feature f at gammas[k]";
    json columns = json::array();
    for (std::size_t gvf : recorded_) {
      const std::size_t per = cb::sensor_count + coder.dimension();
      columns.push_back(std::string(cb::sensors()[gvf % per].name) + " gamma=" + json(gammas_[gvf / per]).dump());
    }
    j["prediction_columns"] = columns;
    j["prediction_gvfs"] = recorded_;
    j["record_every"] = opt_.record_every;
    j["files"] = {{"sensors.npy", "(steps+1) x 53 float64: raw readings of the observation at each time t"},
                  {"actions.npy", "steps x 3 float64: the wheel commands taken from t to t+1"},
                  {"predictions.npy", "(steps/record_every+1) x prediction_gvfs float32: v_t at t = 0, record_every, "
                                      "2 record_every, ..."},
                  {"weights.npy", opt_.weights ? "gvf_count x n float32: final weights theta"
                                               : "left out (--no-weights)"},
                  {"step_times_us.npy", "steps float32: rank 0's time of each step (broadcast, its shard, agreement)"}};
    j["step_time_us"] = {{"mean", s.step_mean()},
                         {"p50", s.step_quantile(0.5)},
                         {"p99", s.step_quantile(0.99)},
                         {"max", s.step_quantile(1.0)}};
    json per_rank = json::array();
    for (std::size_t r = 0; r < c.counts.size(); ++r) {
      const auto& k = c.counts[r];
      per_rank.push_back({{"rank", r},
                          {"broadcasts", k.broadcasts},
                          {"broadcast_bytes", k.broadcast_bytes},
                          {"broadcast_seconds", k.broadcast_seconds},
                          {"step_control_seconds", c.control_seconds[r]},
                          {"agreement_seconds", k.agreement_seconds},
                          {"gathers", k.gathers},
                          {"gather_bytes_sent", k.gather_bytes},
                          {"gather_seconds", k.gather_seconds},
                          {"peak_rss_mb", c.peak_rss_mb[r]}});
    }
    j["communication"] = per_rank;
    j["wall_seconds"] = wall;
    j["realtime_overruns"] = overruns_;
    write_file_atomically(folder_ / "manifest.json", j.dump(2) + "\n");
  }

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1, ranks_here_ = 1;
  options opt_;
  run_identity identity_;
  long steps_ = 0;
  bool resumable_ = true;
  std::vector<double> gammas_;
  std::vector<std::size_t> recorded_;
  std::string layout_text_;
  std::optional<nd::sharded_pipeline<local_pipeline>> horde_;
  typename nd::sharded_pipeline<local_pipeline>::vector gathered_;
  std::vector<float> step_us_;
  double control_seconds_ = 0.0;
  // Rank 0's:
  std::unique_ptr<source> input_;
  std::filesystem::path folder_;
  std::optional<run_folder_lock> lock_;  // rank 0's hold on a fresh run's folder (a resumed run's: sharded.cpp's)
  folder_identity folder_id_;            // rank 0's: checked before each save by path
  long checkpointed_at_ = -1;            // the steps done at the last checkpoint, -1 before one
  bool finished_ = false;                // resumed, and complete already: nothing to do
  std::optional<nexting::io::checkpoint> shard_;  // a resumed rank's shard, checked before the folder is touched
  nexting::io::npy_row_writer<double> sensor_file_, action_file_;
  nexting::io::npy_row_writer<float> prediction_file_;
  cb::missing_values missing_{opt_.hold_missing ? cb::missing_policy::hold : cb::missing_policy::error};
  Eigen::VectorXd raw_ = Eigen::VectorXd::Zero(cb::sensor_count);
  Eigen::Vector3d action_ = Eigen::Vector3d::Zero();
  std::vector<float> row_;
  std::vector<double> seen_lo_ = std::vector<double>(cb::sensor_count, INFINITY),
                      seen_hi_ = std::vector<double>(cb::sensor_count, -INFINITY);
  long overruns_ = 0;
};

/// MPI for the length of one job: initialised here unless already (nexting.mpi's mpi4py), finalised after.
class mpi_session {
 public:
  mpi_session() {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (initialised) return;
    int provided = 0;
    nd::check_mpi(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    owned_ = true;
  }
  ~mpi_session() {
    if (owned_) MPI_Finalize();
  }
  mpi_session(const mpi_session&) = delete;
  mpi_session& operator=(const mpi_session&) = delete;

 private:
  bool owned_ = false;
};

}  // namespace critterbot_nexting
