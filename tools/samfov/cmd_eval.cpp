// samfov eval DATASET... --out DIR: offline evaluation of recorded sequences (ASL/EuRoC layout,
// datasets/README.md) with samfov's perception, tracker, occlusion oracle and FoV optimizer;
// samfov eval merge DIR... --out DIR combines shard outputs into the same summary and report.
// Exit 0: everything evaluated; 3: something was skipped (named in summary.json); 1: bad input.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>

#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/control/controller_gains_io.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/eval/campaign_summary.hpp"
#include "samfov/eval/sequence_evaluator.hpp"
#include "samfov/eval/sequence_output.hpp"
#include "samfov/eval/shard.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/default_camera_path.hpp"

namespace samfov::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct EvalCliOptions {
  std::vector<std::string> datasets;
  std::string out_dir;
  std::string scene;
  std::string urdf;
  std::string config;
  std::string gains;
  std::vector<std::string> cameras;
  int jobs = 1;
  std::string shard = "1/1";
  int fov_every = 1;
  bool no_plot = false;
  bool quiet = false;
  std::vector<std::string> merge_dirs;
};

/// Progress on stderr: a bar on a terminal, a line every 5 s otherwise.
class Progress {
 public:
  Progress(int total, bool quiet)
      : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}
  void add() {
    const int done = ++done_;
    if (quiet_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (!tty_ && elapsed - last_print_ < 5.0 && done < total_) return;
    if (tty_ && elapsed - last_print_ < 0.1 && done < total_) return;
    last_print_ = elapsed;
    const double fps = elapsed > 0 ? done / elapsed : 0.0;
    const double left = fps > 0 ? (total_ - done) / fps : 0.0;
    if (tty_) {
      const int width = 30;
      const int filled = total_ > 0 ? width * done / total_ : width;
      std::fprintf(stderr, "\r[%s%s] %d/%d frames  %.1f fps  %d:%02d left ",
                   std::string(static_cast<std::size_t>(filled), '=').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), done, total_,
                   fps, static_cast<int>(left) / 60, static_cast<int>(left) % 60);
    } else {
      std::fprintf(stderr, "samfov eval: %d/%d frames, %.1f fps, %.0f s left\n", done, total_, fps,
                   left);
    }
  }
  void finish() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  int total_;
  bool quiet_, tty_;
  Clock::time_point start_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
  double last_print_ = -1e9;
};

/// Plots (tools/plot_eval.py) and the campaign files from the sequences in OUT/sequences.
int finishCampaign(const std::string& out_dir, const std::vector<eval::SequenceResult>& sequences,
                   bool no_plot) {
  std::vector<std::string> plots;
  if (!no_plot) {
    std::string message;
    if (mission::runToolScript("plot_eval.py", out_dir, &message) != 0) {
      std::fprintf(stderr, "samfov eval: warning: plotting failed (%s)\n", message.c_str());
    }
    for (const char* p : {"errors.png", "visibility.png", "fov_scores.png", "error_hist.png"})
      if (fs::exists(fs::path(out_dir) / p)) plots.push_back(p);
  }
  eval::writeCampaign(out_dir, sequences, plots);
  int skipped = 0, evaluated = 0;
  for (const eval::SequenceResult& s : sequences) {
    skipped += static_cast<int>(s.skipped.size());
    evaluated += static_cast<int>(s.rows.size());
  }
  std::printf(
      "  %zu sequences, %d frames evaluated, %d items skipped or repaired; wrote %s/"
      "summary.json and report.md\n",
      sequences.size(), evaluated, skipped, out_dir.c_str());
  return skipped > 0 ? 3 : 0;
}

int evalCli(const EvalCliOptions& opt) {
  const eval::Shard shard = eval::parseShard(opt.shard);
  const std::vector<std::string> all = eval::sortedDatasets(opt.datasets);
  const std::vector<std::string> names = eval::sequenceNames(all);
  const std::vector<std::size_t> mine = eval::shardSelection(all.size(), shard);

  const RobotModel model = loadUrdf(opt.urdf.empty() ? defaultUrdfPath() : opt.urdf);
  const Scene scene = loadScene(opt.scene.empty() ? defaultScenePath() : opt.scene);
  const fov::FovConfig fov_config =
      fov::loadFovConfig(opt.config.empty() ? fov::defaultFovConfigPath() : opt.config);
  eval::EvalOptions options;
  options.fov_every = opt.fov_every;
  if (!opt.gains.empty()) options.p_W_S = loadControllerGains(opt.gains).platform.p_W_S;
  // Fallback camera files (a camera whose sensor.yaml is missing or names no mount).
  std::vector<CameraModel> cameras;
  std::vector<std::string> camera_files = opt.cameras;
  if (camera_files.empty()) camera_files = {defaultCameraPath("cam0"), defaultCameraPath("cam1")};
  for (std::size_t i = 0; i < camera_files.size(); ++i) {
    CameraModel cam = loadCameraCalibration(camera_files[i]);
    requireExtrinsics(cam, camera_files[i], "samfov eval --camera");
    if (cam.name.empty()) cam.name = "cam" + std::to_string(i);
    cameras.push_back(cam);
  }

  // Load every dataset of the shard first (cheap: no image is decoded), for the frame count.
  struct Job {
    std::string name;
    std::string path;
    std::unique_ptr<dataset::Dataset> data;
    std::string error;
  };
  std::vector<Job> jobs;
  int total_frames = 0;
  for (std::size_t i : mine) {
    Job job;
    job.name = names[i];
    job.path = all[i];
    try {
      job.data = std::make_unique<dataset::Dataset>(dataset::loadDataset(all[i]));
      for (const auto& c : job.data->cameras) total_frames += static_cast<int>(c.frames.size());
    } catch (const Error& e) {
      job.error = e.what();
      std::fprintf(stderr, "samfov eval: error: %s\n", e.what());
    }
    jobs.push_back(std::move(job));
  }
  std::printf("samfov eval: shard %d/%d: %zu of %zu sequences, %d camera frames, %d jobs\n",
              shard.index, shard.count, jobs.size(), all.size(), total_frames, opt.jobs);
  std::fflush(stdout);

  Progress progress(total_frames, opt.quiet);
  const std::string seq_root = opt.out_dir + "/sequences";
  // Made even when this shard has no sequence, so that its (empty) output merges.
  std::error_code ec;
  fs::create_directories(seq_root, ec);
  if (ec) throw Error(seq_root, "cannot create the folder: " + ec.message());
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::vector<std::string> errors;
  const auto worker = [&] {
    eval::SequenceEvaluator evaluator(model, scene, fov_config, cameras, options);
    for (std::size_t k; (k = next++) < jobs.size();) {
      Job& job = jobs[k];
      eval::SequenceResult result;
      if (job.data) {
        try {
          result = evaluator.evaluate(*job.data, [&](int) { progress.add(); });
        } catch (const std::exception& e) {  // never lose the batch to one sequence
          result = eval::SequenceResult{};
          result.skipped.push_back({job.path, 0, "evaluation_failed", e.what(), false});
        }
      } else {
        result.skipped.push_back({job.path, 0, "unreadable_dataset", job.error, false});
      }
      result.name = job.name;
      result.dir = job.path;
      try {
        eval::writeSequence(seq_root + "/" + job.name, result);
      } catch (const Error& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        errors.push_back(e.what());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int i = 1; i < std::max(1, std::min<int>(opt.jobs, static_cast<int>(jobs.size()))); ++i)
    threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  progress.finish();
  for (const std::string& e : errors) std::fprintf(stderr, "samfov eval: error: %s\n", e.c_str());
  if (!errors.empty()) return 1;
  const double wall = progress.elapsed();

  // The campaign from the files just written, exactly as a merge would read them.
  std::vector<eval::SequenceResult> sequences;
  int evaluated = 0;
  for (const Job& job : jobs) {
    sequences.push_back(eval::readSequence(seq_root + "/" + job.name));
    evaluated += static_cast<int>(sequences.back().rows.size());
  }
  std::printf("  %d frames in %.1f s wall: %.1f frames per second (decoding included)\n", evaluated,
              wall, wall > 0 ? evaluated / wall : 0.0);
  return finishCampaign(opt.out_dir, sequences, opt.no_plot);
}

int mergeCli(const EvalCliOptions& opt) {
  std::vector<eval::SequenceResult> sequences;
  const std::string seq_root = opt.out_dir + "/sequences";
  std::error_code ec;
  fs::create_directories(seq_root, ec);
  if (ec) throw Error(seq_root, "cannot create the folder: " + ec.message());
  std::vector<std::string> seen;
  for (const std::string& dir : opt.merge_dirs) {
    const fs::path root = fs::path(dir) / "sequences";
    if (!isDirectory(root.string()))
      throw Error(dir, "not an eval output (expected a sequences/ folder)");
    std::vector<fs::path> seqs;
    for (const fs::directory_entry& e : fs::directory_iterator(root))
      if (e.is_directory()) seqs.push_back(e.path());
    std::sort(seqs.begin(), seqs.end());
    for (const fs::path& p : seqs) {
      const std::string name = p.filename().string();
      if (std::find(seen.begin(), seen.end(), name) != seen.end())
        throw Error(p.string(), "sequence '" + name + "' is in two of the merged outputs");
      seen.push_back(name);
      sequences.push_back(eval::readSequence(p.string()));
      const fs::path target = fs::path(seq_root) / name;
      if (fs::weakly_canonical(p) != fs::weakly_canonical(target)) {
        fs::create_directories(target);
        for (const char* f : {"frames.csv", "tags.csv", "features.csv", "sequence.json"})
          fs::copy_file(p / f, target / f, fs::copy_options::overwrite_existing);
      }
    }
  }
  std::printf("samfov eval merge: %zu outputs, %zu sequences\n", opt.merge_dirs.size(),
              sequences.size());
  return finishCampaign(opt.out_dir, sequences, opt.no_plot);
}

const Registrar registrar("eval", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<EvalCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Evaluate recorded sequences (ASL/EuRoC layout, datasets/README.md): detections, errors "
      "against the ground truth, occlusion, FoV score and the optimizer's best yaw per frame");
  sub->add_option("datasets", opt->datasets, "dataset folders");
  sub->add_option("--out", opt->out_dir, "output folder (required)");
  sub->add_option("--scene", opt->scene, "scene YAML (default models/scene.yaml)");
  sub->add_option("--urdf", opt->urdf, "robot URDF (default models/sam.urdf)");
  sub->add_option("--config", opt->config, "FoV config YAML (default models/fov/default.yaml)");
  sub->add_option("--gains", opt->gains,
                  "controller gains YAML: its platform.p_W_S is the tilt's suspension point");
  sub->add_option("--camera", opt->cameras,
                  "camera files used where a sensor.yaml is missing or names no mount (default "
                  "calib/cam0.yaml calib/cam1.yaml)");
  sub->add_option("--jobs", opt->jobs, "sequences evaluated in parallel")->check(numberIn(1, 256));
  sub->add_option("--shard", opt->shard, "evaluate shard I of N (every N-th sorted sequence)");
  sub->add_option("--fov-every", opt->fov_every,
                  "the FoV optimizer on every N-th cam0 frame (0: never)")
      ->check(numberIn(0, 1000000));
  sub->add_flag("--no-plot", opt->no_plot, "skip the matplotlib plots");
  sub->add_flag("--quiet", opt->quiet, "no progress on stderr");
  CLI::App* merge = sub->add_subcommand(
      "merge", "Merge the outputs of `samfov eval --shard` runs into one summary and report");
  merge->add_option("dirs", opt->merge_dirs, "shard output folders")->required();
  merge->add_option("--out", opt->out_dir, "output folder")->required();
  merge->add_flag("--no-plot", opt->no_plot, "skip the matplotlib plots");
  sub->require_subcommand(0, 1);
  return [opt, merge] {
    if (merge->parsed()) return mergeCli(*opt);
    if (opt->datasets.empty()) throw Error("samfov eval", "no dataset folder given");
    if (opt->out_dir.empty()) throw Error("samfov eval", "--out is required");
    return evalCli(*opt);
  };
});

}  // namespace
}  // namespace samfov::cli
