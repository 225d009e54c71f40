#include "client/cli/batch.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <system_error>
#include <thread>

#include <nlohmann/json.hpp>

#include "client/cli/commands.h"
#include "client/cli/progress_bar.h"
#include "client/cli/rpc_calls.h"
#include "client/common/bvh_stdio.h"

namespace circumplex::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kFirstBackoffS = 0.2;
constexpr double kMaxBackoffS = 5.0;
constexpr int kMaxJobs = 256;

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

bool HasBvhExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".bvh";
}

bool Hidden(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name[0] == '.';
}

// One input of the batch: where it is read, and its path relative to the
// folder it was found in (the file name for a file given by name), which
// names its output.
struct Input {
  std::string path;
  fs::path relative;
  bool from_folder = false;
};

std::vector<Input> ExpandInputs(const std::vector<std::string>& args, bool recursive) {
  std::vector<Input> out;
  for (const std::string& arg : args) {
    if (client::IsStdio(arg)) {
      throw CLI::ValidationError("file", "'-' (stdin) takes one file, not a batch");
    }
    std::error_code ec;
    if (!fs::is_directory(arg, ec)) {
      out.push_back({arg, fs::path(arg).filename(), false});
      continue;
    }
    std::vector<fs::path> found;
    auto take = [&](const fs::directory_entry& e, const fs::path& rel) {
      std::error_code fec;
      if (e.is_regular_file(fec) && HasBvhExtension(e.path()) && !Hidden(e.path())) {
        found.push_back(rel);
      }
    };
    if (recursive) {
      fs::recursive_directory_iterator it(arg, fs::directory_options::skip_permission_denied, ec);
      for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_directory() && Hidden(it->path())) {
          it.disable_recursion_pending();
          continue;
        }
        take(*it, it->path().lexically_relative(arg));
      }
    } else {
      for (fs::directory_iterator it(arg, ec); !ec && it != fs::directory_iterator();
           it.increment(ec)) {
        take(*it, it->path().filename());
      }
    }
    if (ec) throw CLI::ValidationError("file", "cannot list " + arg + ": " + ec.message());
    std::sort(found.begin(), found.end());
    for (const fs::path& rel : found) {
      out.push_back({(fs::path(arg) / rel).lexically_normal().string(), rel, true});
    }
  }
  return out;
}

struct Point {
  double valence = 0, arousal = 0;
  std::string word;
};

enum class Outcome { kPending, kOk, kSkipped, kFailed, kRetryable };

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kOk: return "ok";
    case Outcome::kSkipped: return "skipped";
    case Outcome::kFailed: return "failed";
    case Outcome::kRetryable: return "retryable";
    default: return "pending";
  }
}

struct Row {
  std::string file;
  std::string output;  // empty: none (analyze without --out-dir)
  Outcome outcome = Outcome::kPending;
  std::optional<Point> before, after;
  double seconds = 0;
  int attempts = 0;
  std::string code;    // the gRPC code of a failed call; empty for a local error
  std::string reason;  // its google.rpc ErrorInfo reason ("QUEUE_FULL"), if any
  std::string error;
};

// One bar for the whole batch: the finished files, plus what the running
// calls report of themselves (Stylize's progress), over all the files.
class BatchProgress {
 public:
  BatchProgress(bool enabled, int total, int done, int workers)
      : bar_(enabled), total_(total), done_(done), running_(workers, 0.0) {}
  void Running(int worker, double fraction) {
    std::lock_guard<std::mutex> lock(mu_);
    running_[worker] = std::clamp(fraction, 0.0, 1.0);
    Draw();
  }
  void Finished(int worker) {
    std::lock_guard<std::mutex> lock(mu_);
    running_[worker] = 0;
    ++done_;
    Draw();
  }
  void Finish() {
    std::lock_guard<std::mutex> lock(mu_);
    bar_.Finish();
  }

 private:
  void Draw() {
    if (!bar_.active() || total_ == 0) return;
    double sum = done_;
    for (const double f : running_) sum += f;
    char stage[32];
    std::snprintf(stage, sizeof(stage), "%d/%d files", done_, total_);
    bar_.Update(stage, done_ == total_ ? 1.0 : std::min(sum / total_, 0.999));
  }

  std::mutex mu_;
  ProgressBar bar_;
  const int total_;
  int done_;
  std::vector<double> running_;
};

// Worth sending again: the server (or a replica behind a proxy) is down or
// loading, busy for now (it says when to come back), or the proxy reset the
// stream when the replica serving it went away.
bool Retryable(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE: return true;
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return DecodeErrorDetails(status).retry_delay_s >= 0;
    case grpc::StatusCode::INTERNAL:
      return status.error_message().find("RST_STREAM") != std::string::npos;
    default: return false;
  }
}

// Seconds to wait before attempt `attempt` + 1 (attempt counts from 1).
double BackoffSeconds(int attempt, const grpc::Status& status, std::mt19937& rng) {
  const double backoff =
      std::min(kMaxBackoffS, kFirstBackoffS * std::pow(2.0, std::min(attempt - 1, 10)));
  std::uniform_real_distribution<double> jitter(0.75, 1.25);
  return std::max(backoff * jitter(rng), DecodeErrorDetails(status).retry_delay_s);
}

// Writes `text` to a hidden file beside `path` and renames it into place:
// `path` exists only when whole.
Status WriteAtomically(const fs::path& path, const std::function<Status(const std::string&)>& write,
                       int index) {
  const fs::path temp =
      path.parent_path() / ("." + path.filename().string() + ".part-" + std::to_string(getpid()) +
                            "-" + std::to_string(index));
  Status wrote = write(temp.string());
  std::error_code ec;
  if (wrote.ok()) {
    fs::rename(temp, path, ec);
    if (ec)
      wrote = Status(StatusCode::kUnavailable, "cannot rename " + temp.string() + " to " +
                                                   path.string() + ": " + ec.message());
  }
  if (!wrote.ok()) fs::remove(temp, ec);
  return wrote;
}

Status WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return Status(StatusCode::kUnavailable, "cannot write " + path);
  return Status::Ok();
}

// A finished analyze output: the JSON of an AnalyzeEmotionResponse with its
// point (what the table shows for it), or nothing (redo it).
std::optional<Point> ReadAnalysis(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& p = j.at("point");
    return Point{p.at("valence").get<double>(), p.at("arousal").get<double>(),
                 j.at("nearest_word").get<std::string>()};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool Finished(const Row& row, BatchKind kind, std::optional<Point>* before) {
  std::error_code ec;
  if (!fs::is_regular_file(row.output, ec) || fs::file_size(row.output, ec) == 0 || ec) {
    return false;
  }
  if (kind == BatchKind::kStylize) return true;
  *before = ReadAnalysis(row.output);
  return before->has_value();
}

Point ToPoint(const pb::AffectPoint& p, const std::string& word) {
  return {p.valence(), p.arousal(), word};
}

class Runner {
 public:
  Runner(const BatchCall& call, const BatchFlags& flags, const ConnectionFlags& connection,
         std::vector<Row>* rows)
      : call_(call), flags_(flags), connection_(connection), rows_(*rows) {}

  void Run(const std::vector<int>& todo, int workers, BatchProgress* progress) {
    // Made here, not in the threads: MakeChannel exits on a bad TLS or
    // token file.
    std::vector<std::shared_ptr<grpc::Channel>> channels;
    for (int w = 0; w < workers; ++w) {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(kMaxReceiveMessageBytes);
      args.SetMaxSendMessageSize(-1);
      args.SetInt("circumplex.batch_worker", w);  // a connection of its own
      channels.push_back(MakeChannel(connection_, std::move(args)));
    }
    std::atomic<size_t> next{0};
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) {
      threads.emplace_back([&, w]() {
        const std::shared_ptr<grpc::Channel>& channel = channels[w];
        auto stub = pb::StylizerService::NewStub(channel);
        std::mt19937 rng(std::random_device{}() + static_cast<unsigned>(w));
        for (size_t i; (i = next++) < todo.size();) {
          const int index = todo[i];
          const Clock::time_point start = Clock::now();
          Process(index, *channel, *stub, rng, [&](double f) { progress->Running(w, f); });
          rows_[index].seconds = std::chrono::duration<double>(Clock::now() - start).count();
          progress->Finished(w);
        }
      });
    }
    for (std::thread& t : threads) t.join();
  }

 private:
  void Process(int index, grpc::Channel& channel, pb::StylizerService::Stub& stub,
               std::mt19937& rng, const std::function<void(double)>& on_progress) {
    Row& row = rows_[index];
    const bool stylize = call_.kind == BatchKind::kStylize;
    const char* rpc = stylize ? "Stylize" : "AnalyzeEmotion";
    std::vector<pb::StylizeRequest> stylize_requests;
    std::vector<pb::AnalyzeEmotionRequest> analyze_requests;
    {  // the requests hold the clip: the upload goes once they are built
      Result<ClipUpload> upload = LoadClipUpload(row.file, call_.upload);
      if (!upload.ok()) {
        row.outcome = Outcome::kFailed;
        row.error = OneLine(upload.status().message());
        return;
      }
      if (stylize) {
        stylize_requests = StylizeRequests(*upload, call_.stylize);
      } else {
        analyze_requests = AnalyzeRequests(*upload, call_.window_stride);
      }
    }

    grpc::Status status;
    StylizeOutcome outcome;
    pb::AnalyzeEmotionResponse report;
    for (int attempt = 1;; ++attempt) {
      row.attempts = attempt;
      grpc::ClientContext context;
      SetDeadline(&context, call_.deadline_s);
      if (stylize) {
        outcome = StylizeOutcome();
        status = CallStylize(
            stub, &context, stylize_requests,
            [&on_progress](const pb::Progress& p) { on_progress(p.fraction()); }, &outcome);
      } else {
        report.Clear();
        status = CallAnalyze(stub, &context, analyze_requests, &report);
      }
      if (status.ok() || !Retryable(status) || attempt > flags_.retries) break;
      on_progress(0.0);
      std::this_thread::sleep_for(
          std::chrono::duration<double>(BackoffSeconds(attempt, status, rng)));
    }
    if (!status.ok()) {
      row.code = GrpcCodeName(status.error_code());
      row.reason = DecodeErrorDetails(status).reason;
      row.error = OneLine(RpcErrorLine(rpc, status, &channel, connection_, call_.deadline_s));
      if (row.attempts > 1) row.error += " (" + std::to_string(row.attempts) + " attempts)";
      row.outcome = Retryable(status) || RpcExitCode(status.error_code()) == kExitRetryable
                        ? Outcome::kRetryable
                        : Outcome::kFailed;
      return;
    }
    if (stylize) {
      const pb::StylizeSummary& s = outcome.summary;
      row.before = ToPoint(s.input(), s.input_word());
      row.after = ToPoint(s.achieved(), s.achieved_word());
    } else {
      row.before = ToPoint(report.point(), report.nearest_word());
    }
    if (!row.output.empty()) {
      const Status wrote = WriteAtomically(
          row.output,
          [&](const std::string& temp) {
            return stylize ? WriteBvhFile(temp, *outcome.output)
                           : WriteText(temp, ToJson(report) + "\n");
          },
          index);
      if (!wrote.ok()) {
        row.outcome = Outcome::kFailed;
        row.error = OneLine(wrote.message());
        return;
      }
    }
    row.outcome = Outcome::kOk;
  }

  const BatchCall& call_;
  const BatchFlags& flags_;
  const ConnectionFlags& connection_;
  std::vector<Row>& rows_;
};

std::string PointText(const std::optional<Point>& p) {
  if (!p) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%+.3f %+.3f ", p->valence, p->arousal);
  return buf + p->word;
}

nlohmann::ordered_json OrNull(const std::string& s) {
  return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s);
}

nlohmann::ordered_json PointJson(const std::optional<Point>& p) {
  if (!p) return nullptr;
  return {{"valence", p->valence}, {"arousal", p->arousal}, {"word", p->word}};
}

struct Counts {
  int ok = 0, skipped = 0, failed = 0, retryable = 0;
};

void PrintTable(const std::vector<Row>& rows, const Counts& n, double seconds, int jobs,
                const BatchFlags& flags) {
  std::vector<std::vector<std::string>> cells = {
      {"file", "result", "before", "after", "seconds", "error"}};
  for (const Row& r : rows) {
    char secs[32] = "";
    if (r.outcome != Outcome::kSkipped) std::snprintf(secs, sizeof(secs), "%.2f", r.seconds);
    cells.push_back(
        {r.file, OutcomeName(r.outcome), PointText(r.before), PointText(r.after), secs, r.error});
  }
  std::vector<size_t> width(cells[0].size(), 0);
  for (const auto& line : cells) {
    for (size_t c = 0; c < line.size(); ++c) width[c] = std::max(width[c], line[c].size());
  }
  for (const auto& line : cells) {
    std::string text;
    for (size_t c = 0; c < line.size(); ++c) {
      const bool last = c + 1 == line.size();
      std::string cell = line[c];
      if (c == 4) cell = std::string(width[c] - cell.size(), ' ') + cell;  // numbers right
      if (!last) cell += std::string(width[c] - cell.size() + 2, ' ');
      text += cell;
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    std::printf("%s\n", text.c_str());
  }
  std::printf(
      "%zu files: %d ok, %d skipped (done before), %d failed, %d retryable; %.2f s with -j %d",
      rows.size(), n.ok, n.skipped, n.failed, n.retryable, seconds, jobs);
  if (!flags.out_dir.empty()) std::printf("; outputs in %s", flags.out_dir.c_str());
  std::printf("\n");
}

void PrintJson(const std::vector<Row>& rows, const Counts& n, double seconds, int jobs,
               int exit_code, const BatchFlags& flags) {
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  for (const Row& r : rows) {
    files.push_back({{"file", r.file},
                     {"output", OrNull(r.output)},
                     {"result", OutcomeName(r.outcome)},
                     {"before", PointJson(r.before)},
                     {"after", PointJson(r.after)},
                     {"seconds", r.seconds},
                     {"attempts", r.attempts},
                     {"code", OrNull(r.code)},
                     {"reason", OrNull(r.reason)},
                     {"error", OrNull(r.error)}});
  }
  const nlohmann::ordered_json out = {{"files", files},
                                      {"summary",
                                       {{"files", rows.size()},
                                        {"ok", n.ok},
                                        {"skipped", n.skipped},
                                        {"failed", n.failed},
                                        {"retryable", n.retryable},
                                        {"seconds", seconds},
                                        {"jobs", jobs},
                                        {"out_dir", OrNull(flags.out_dir)},
                                        {"exit_code", exit_code}}}};
  std::printf("%s\n", out.dump(2).c_str());
}

}  // namespace

void AddBatchFlags(CLI::App* cmd, BatchFlags* flags, BatchKind kind) {
  const bool stylize = kind == BatchKind::kStylize;
  cmd->add_option("--out-dir", flags->out_dir,
                  stylize ? "Batch: write each edited clip to DIR/<name><suffix>.bvh"
                          : "Batch: write each report to DIR/<name><suffix>.json");
  cmd->add_option("--suffix", flags->suffix,
                  "Batch: appended to each output's name (e.g. _sad: walk_sad.bvh)");
  cmd->add_option("-j,--jobs", flags->jobs, "Batch: files sent to the server at once")
      ->check(CLI::Range(1, kMaxJobs))
      ->capture_default_str();
  cmd->add_option("--retries", flags->retries,
                  "Batch: times a file is sent again after a retryable failure (server down, "
                  "busy or restarting)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_flag("--recursive", flags->recursive, "Batch: also take *.bvh in subfolders");
  cmd->add_flag("--force", flags->force, "Batch: redo outputs that already exist");
  if (!stylize) cmd->add_flag("--no-progress", flags->no_progress, "Batch: no progress bar");
}

bool IsBatch(const std::vector<std::string>& inputs, const BatchFlags& flags) {
  if (inputs.size() != 1 || !flags.out_dir.empty()) return true;
  std::error_code ec;
  return !client::IsStdio(inputs[0]) && fs::is_directory(inputs[0], ec);
}

int RunBatch(const std::vector<std::string>& inputs, const BatchCall& call, const BatchFlags& flags,
             const ConnectionFlags& connection) {
  const Clock::time_point start = Clock::now();
  const bool stylize = call.kind == BatchKind::kStylize;
  if (stylize && flags.out_dir.empty()) {
    throw CLI::ValidationError("--out-dir",
                               "a batch of stylize writes into --out-dir DIR (-o is for one file)");
  }
  std::vector<Input> found = ExpandInputs(inputs, flags.recursive);
  auto output_path = [&](const Input& in) {
    if (flags.out_dir.empty()) return std::string();
    fs::path name = in.relative;
    name.replace_filename(name.stem().string() + flags.suffix + (stylize ? ".bvh" : ".json"));
    return (fs::path(flags.out_dir) / name).lexically_normal().string();
  };
  auto canonical = [](const std::string& path) {
    std::error_code ec;
    return fs::weakly_canonical(path, ec).string();
  };
  if (!flags.out_dir.empty()) {
    // Writing into the folder read (with a suffix): what an earlier run
    // wrote there is output, not input.
    // (Its own output is the input itself without a suffix: refused below.)
    std::set<std::string> others;
    for (const Input& in : found) {
      const std::string out = canonical(output_path(in));
      if (out != canonical(in.path)) others.insert(out);
    }
    found.erase(std::remove_if(found.begin(), found.end(),
                               [&](const Input& in) {
                                 return in.from_folder && others.count(canonical(in.path)) != 0;
                               }),
                found.end());
  }
  if (found.empty()) {
    return ReportLocalError(NotFoundError(inputs.size() == 1 ? "no .bvh files in " + inputs[0]
                                                             : "no .bvh files in the inputs"));
  }

  std::vector<Row> rows(found.size());
  std::map<std::string, std::string> output_of;  // canonical output -> input
  std::map<std::string, std::string> inputs_at;  // canonical input -> input
  for (const Input& in : found) inputs_at[canonical(in.path)] = in.path;
  for (size_t i = 0; i < found.size(); ++i) {
    rows[i].file = found[i].path;
    rows[i].output = output_path(found[i]);
    if (rows[i].output.empty()) continue;
    const std::string key = canonical(rows[i].output);
    if (inputs_at.count(key) != 0) {
      throw CLI::ValidationError("--out-dir", rows[i].output + " would overwrite the input " +
                                                  inputs_at[key] + " (give --suffix)");
    }
    const auto [at, fresh] = output_of.emplace(key, found[i].path);
    if (!fresh) {
      throw CLI::ValidationError("--out-dir", found[i].path + " and " + at->second +
                                                  " would both write " + rows[i].output);
    }
  }

  // What is done already, and where the rest goes.
  std::vector<int> todo;
  for (size_t i = 0; i < rows.size(); ++i) {
    Row& row = rows[i];
    if (!row.output.empty()) {
      std::optional<Point> before;
      if (!flags.force && Finished(row, call.kind, &before)) {
        row.outcome = Outcome::kSkipped;
        row.before = before;
        continue;
      }
      std::error_code ec;
      fs::create_directories(fs::path(row.output).parent_path(), ec);
      if (ec) {
        return ReportLocalError(Status(
            StatusCode::kUnavailable,
            "cannot create " + fs::path(row.output).parent_path().string() + ": " + ec.message()));
      }
    }
    todo.push_back(static_cast<int>(i));
  }

  const int workers = std::max(1, std::min<int>(flags.jobs, static_cast<int>(todo.size())));
  {
    BatchProgress progress(call.progress, static_cast<int>(rows.size()),
                           static_cast<int>(rows.size() - todo.size()), workers);
    if (!todo.empty()) Runner(call, flags, connection, &rows).Run(todo, workers, &progress);
    progress.Finish();
  }

  Counts n;
  for (const Row& r : rows) {
    switch (r.outcome) {
      case Outcome::kOk: ++n.ok; break;
      case Outcome::kSkipped: ++n.skipped; break;
      case Outcome::kRetryable: ++n.retryable; break;
      default: ++n.failed;
    }
  }
  const int exit_code = n.failed > 0 ? kExitFailure : n.retryable > 0 ? kExitRetryable : kExitOk;
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (connection.json) {
    PrintJson(rows, n, seconds, flags.jobs, exit_code, flags);
  } else {
    PrintTable(rows, n, seconds, flags.jobs, flags);
  }
  std::fflush(stdout);
  return exit_code;
}

}  // namespace circumplex::cli
