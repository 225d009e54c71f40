// Batches: `circumplex stylize` and `circumplex analyze` over many clips.
//
//   circumplex stylize clips/ --to sad --out-dir sad/ -j 4 [--suffix _sad]
//   circumplex analyze a.bvh b.bvh clips/ [--out-dir reports/] -j 4
//
// A command runs as a batch when it is given more than one input, a folder
// (its *.bvh files, sorted by name; --recursive descends, keeping the
// relative path for the output) or --out-dir. One file without --out-dir is
// the single-file form, unchanged; "-" (stdin) is single-file only.
//
// -j N workers call the server at once, each on its own channel (so behind
// a load balancer the calls spread over the replicas). Results go into
// --out-dir: stylize writes DIR/<stem><suffix>.bvh, analyze (only when
// --out-dir is given) DIR/<stem><suffix>.json, the AnalyzeEmotionResponse as
// `analyze --json` prints it. Each output is written to a hidden temporary
// file beside it and renamed into place, so an output that exists is
// complete; a rerun skips those (no call is made) unless --force.
//
// One bad file (unreadable, unparsable, refused by the server) is reported
// in its row and does not stop the batch. Failures worth retrying are sent
// again up to --retries times with exponential backoff (0.2 s doubling, at
// most 5 s, with jitter), never sooner than the server's RetryInfo delay:
// UNAVAILABLE (a replica down or still loading), RESOURCE_EXHAUSTED with a
// RetryInfo (QUEUE_FULL, MEMORY_BUDGET_FULL, CLIENT_SHARE_FULL) and a stream
// a proxy reset mid-reply (INTERNAL "RST_STREAM", e.g. nginx when the
// replica serving it died). The calls have no side effects, so sending one
// again is safe. A passed deadline is not resent (it would take as long
// again) but, as in the single-file form, counts as retryable (exit 75).
//
// One progress bar for the batch on stderr (a terminal only); at the end a
// table on stdout (file, result, before, after, seconds, error), or with
// --json one JSON object {"files": [rows], "summary": {...}}: each row has
// file, output (null without --out-dir), result (ok, skipped, failed,
// retryable), before and after ({valence, arousal, word} or null), seconds,
// attempts (calls sent), code and reason (gRPC code and ErrorInfo reason of
// a failed call, else null) and error; the summary has the counts, the
// seconds, jobs, out_dir and exit_code. For analyze "before" is the clip's
// point and nearest word and "after" is empty; a skipped stylize output has
// neither (no call was made).
//
// Exit code: 0 when every file succeeded (or was skipped as done); 1 when
// any failed for good (a rerun cannot fix it); else 75 when any still failed
// with a retryable error after its retries (a rerun may finish them).
#ifndef CIRCUMPLEX_CLIENT_CLI_BATCH_H_
#define CIRCUMPLEX_CLIENT_CLI_BATCH_H_

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "circumplex/v1/stylizer.pb.h"
#include "client/cli/clip_upload.h"
#include "client/cli/connection.h"

namespace circumplex::cli {

namespace pb = ::circumplex::v1;

struct BatchFlags {
  std::string out_dir;  // empty: analyze prints the table only
  std::string suffix;   // appended to each output's stem
  int jobs = 1;         // concurrent calls
  int retries = 5;      // per file, for retryable failures
  bool recursive = false;
  bool force = false;        // redo outputs that exist
  bool no_progress = false;  // analyze's --no-progress (stylize has its own)
};

enum class BatchKind { kAnalyze, kStylize };

// --out-dir, --suffix, -j/--jobs, --retries, --recursive, --force (and for
// analyze --no-progress).
void AddBatchFlags(CLI::App* cmd, BatchFlags* flags, BatchKind kind);

// Whether `inputs` with `flags` is a batch (see above).
bool IsBatch(const std::vector<std::string>& inputs, const BatchFlags& flags);

// What each file's call is.
struct BatchCall {
  BatchKind kind = BatchKind::kAnalyze;
  pb::StylizeHeader stylize;  // kStylize: the options (no clip)
  int window_stride = 1;      // kAnalyze
  UploadFlags upload;
  double deadline_s = 0;  // per attempt
  bool progress = true;   // the batch's bar (stderr, terminals only)
};

// Runs the batch and prints its table; returns the exit code. Usage errors
// (stdin in a batch, stylize without --out-dir, outputs that would
// overwrite an input or each other) throw CLI::ValidationError before any
// call, as a parse error would (exit 2).
int RunBatch(const std::vector<std::string>& inputs, const BatchCall& call, const BatchFlags& flags,
             const ConnectionFlags& connection);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_BATCH_H_
