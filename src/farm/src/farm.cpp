#include "chiaro/farm/farm.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"

namespace fs = std::filesystem;

namespace chiaro::farm {

namespace {

// An array of strings at `key` of `table` (absent: unchanged).
void read_string_array(ConfigSection& section, const toml::table* table, std::string_view key,
                       std::vector<std::string>& out) {
  section.mark_read(key);
  if (!table) return;
  const toml::node* node = table->get(key);
  if (!node) return;
  const toml::array* array = node->as_array();
  if (!array) throw Error(section.where(key) + ": must be an array of strings");
  out.clear();
  for (const toml::node& item : *array) {
    const auto* text = item.as_string();
    if (!text) throw Error(section.where(key) + ": must be an array of strings");
    out.push_back(text->get());
  }
}

const toml::table* table_of(const toml::table& root, std::string_view name) {
  const toml::node* node = root.get(name);
  return node ? node->as_table() : nullptr;
}

void require_key(const ConfigSection& section, bool present, std::string_view key) {
  if (!present) throw Error(section.where(key) + ": is required");
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string program(const Shot& shot) { return shot.chiaro.empty() ? std::string("chiaro") : shot.chiaro; }

// A path of the shot file as the tasks see it: relative ones in the shot's folder.
std::string in_shot_dir(const Shot& shot, const std::string& p) {
  return p.empty() || fs::path(p).is_absolute() ? p : (fs::path(shot.dir) / p).string();
}

// Reads a path key that must not be empty when present.
bool read_path(ConfigSection& section, std::string_view key, std::string& value) {
  const bool present = section.read(key, value);
  if (present && value.empty()) throw Error(section.where(key) + ": must not be empty");
  return present;
}

}  // namespace

Shot read_shot(const std::string& path) {
  const toml::table root = parse_config_file(path);
  Shot shot;
  shot.file = path;
  std::error_code ec;
  fs::path dir = fs::absolute(path, ec).parent_path();
  shot.dir = dir.lexically_normal().string();
  const toml::table* st = table_of(root, "shot");
  ConfigSection s(st, "shot", path);
  if (!st) throw Error(path + ": [shot] is required");
  require_key(s, s.read("name", shot.name), "name");
  if (shot.name.size() > kMaxShotName) {
    throw Error(s.where("name") + ": " + std::to_string(shot.name.size()) + " characters, more than the " +
                std::to_string(kMaxShotName) + " a shot name may have (it names the jobs and the script files)");
  }
  if (shot.name.empty() || shot.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") != std::string::npos) {
    throw Error(s.where("name") + ": '" + shot.name + "' must be letters, digits, '_', '.' or '-' (it names the jobs)");
  }
  require_key(s, s.read("command", shot.command, {"animate", "render"}), "command");
  read_path(s, "chiaro", shot.chiaro);
  require_key(s, s.read("frames", shot.frames), "frames");
  try {
    parse_frame_spec(shot.frames, 0, kMaxFrameNumber);
  } catch (const Error& e) {
    throw Error(s.where("frames") + ": " + e.what());
  }
  s.read("chunk", shot.chunk, 1, int(kMaxFrames));
  s.finish();
  require_known_sections(root, path, {"shot", shot.command, "video", "resources"});

  const toml::table* ct = table_of(root, shot.command);
  ConfigSection c(ct, shot.command, path);
  if (!ct) throw Error(path + ": [" + shot.command + "] is required (shot.command = '" + shot.command + "')");
  if (shot.command == "animate") {
    require_key(c, read_path(c, "pattern", shot.pattern), "pattern");
    read_path(c, "config", shot.config);
  } else {
    read_path(c, "mask", shot.mask);
    if (!shot.mask.empty() && !has_frame_marker(shot.mask)) {
      throw Error(c.where("mask") + ": '" + shot.mask + "' must be a sequence template ('mask.####.png')");
    }
  }
  const bool scene = read_path(c, "scene", shot.scene);
  if (shot.command == "render") require_key(c, scene, "scene");
  require_key(c, read_path(c, "output", shot.output), "output");
  try {
    check_frame_template(shot.output);
  } catch (const Error& e) {
    throw Error(c.where("output") + ": " + e.what());
  }
  c.read("size", shot.size);
  read_string_array(c, ct, "args", shot.args);
  c.finish();

  const toml::table* vt = table_of(root, "video");
  ConfigSection v(vt, "video", path);
  if (vt) require_key(v, read_path(v, "output", shot.video), "output");
  v.read("fps", shot.fps, 0.001, 1000);
  v.finish();
  if (!shot.video.empty()) {
    // The video job moves the MP4 over video.output: never over an input, a frame or the shot.
    std::vector<NamedPath> inputs{{"the shot file", path}};
    const std::pair<const char*, const std::string*> keys[] = {
        {"pattern", &shot.pattern}, {"config", &shot.config}, {"scene", &shot.scene}};
    for (const auto& [key, p] : keys) {
      if (!p->empty()) inputs.push_back({shot.command + "." + key, in_shot_dir(shot, *p)});
    }
    const std::string video = in_shot_dir(shot, shot.video);
    for (const NamedPath& in : inputs) {
      if (same_file(video, in.path)) {
        throw Error(v.where("output") + ": '" + shot.video + "' is " + in.what + " ('" + in.path +
                    "'): the video job would replace it; give the video its own file");
      }
    }
    if (has_frame_marker(shot.video)) {
      throw Error(v.where("output") + ": '" + shot.video + "' is a frame template; the video is one file ('shot.mp4')");
    }
    const std::vector<int> frames = shot_frames(shot);
    for (std::size_t i = 1; i < frames.size(); ++i) {
      if (frames[i] != frames[i - 1] + 1) {
        throw Error(v.where("output") + ": a video needs consecutive frames, but shot.frames is '" + shot.frames + "'");
      }
    }
  }

  const toml::table* rt = table_of(root, "resources");
  ConfigSection r(rt, "resources", path);
  r.read("cpus", shot.cpus, 1, 256);
  r.read("mem", shot.mem);
  r.read("time", shot.time);
  r.read("partition", shot.partition);
  r.read("retries", shot.retries, 0, 20);
  r.read("retry_delay", shot.retry_delay, 0, 3600);
  r.read("logs", shot.logs);
  if (shot.logs.empty()) throw Error(r.where("logs") + ": must not be empty");
  r.finish();
  return shot;
}

void check_shot_inputs(const Shot& shot) {
  const std::pair<const char*, const std::string*> keys[] = {
      {"pattern", &shot.pattern}, {"config", &shot.config}, {"scene", &shot.scene}};
  for (const auto& [key, p] : keys) {
    if (p->empty()) continue;
    const std::string full = in_shot_dir(shot, *p);
    try {
      require_regular_file(full);
    } catch (const Error& e) {
      throw Error(shot.file + ": " + shot.command + "." + key + ": " + e.what() + " (every task would fail)");
    }
  }
}

std::vector<int> shot_frames(const Shot& shot) { return parse_frame_spec(shot.frames, 0, kMaxFrameNumber); }

std::vector<std::vector<int>> split_chunks(const std::vector<int>& frames, int chunk) {
  if (chunk < 1) throw Error("chunk must be at least 1, not " + std::to_string(chunk));
  std::vector<std::vector<int>> chunks;
  for (std::size_t i = 0; i < frames.size(); i += std::size_t(chunk)) {
    chunks.emplace_back(frames.begin() + long(i), frames.begin() + long(std::min(frames.size(), i + std::size_t(chunk))));
  }
  return chunks;
}

std::string frame_spec(const std::vector<int>& frames) {
  std::string spec;
  for (std::size_t i = 0; i < frames.size();) {
    // The longest arithmetic run from i (a run of two is written as two numbers).
    std::size_t j = i + 1;
    if (j < frames.size()) {
      const int step = frames[j] - frames[i];
      while (j + 1 < frames.size() && frames[j + 1] - frames[j] == step) ++j;
      if (j - i < 2) j = i;  // fewer than three frames: not worth a range
    } else {
      j = i;
    }
    if (!spec.empty()) spec += ",";
    if (j == i) {
      spec += std::to_string(frames[i]);
      i += 1;
      continue;
    }
    const int step = frames[i + 1] - frames[i];
    spec += std::to_string(frames[i]) + "-" + std::to_string(frames[j]);
    if (step != 1) spec += "x" + std::to_string(step);
    i = j + 1;
  }
  return spec;
}

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_./:=,+-") ==
                           std::string::npos) {
    return word;
  }
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ffmpeg_pattern(const std::string& tmpl) {
  check_frame_template(tmpl);
  const std::size_t hash = tmpl.find('#');
  if (hash == std::string::npos) return tmpl;  // already printf's
  std::size_t end = hash;
  while (end < tmpl.size() && tmpl[end] == '#') ++end;
  return tmpl.substr(0, hash) + "%0" + std::to_string(end - hash) + "d" + tmpl.substr(end);
}

namespace {

std::string sbatch_header(const Shot& shot, const std::string& job, const std::string& log) {
  std::string h = "#SBATCH --job-name=" + shot.name + "-" + job + "\n";
  h += "#SBATCH --output=" + shell_quote(shot.dir + "/" + shot.logs + "/" + log) + "\n";
  h += "#SBATCH --open-mode=append\n";  // a requeued task adds to its log
  h += "#SBATCH --chdir=" + shell_quote(shot.dir) + "\n";
  if (!shot.partition.empty()) h += "#SBATCH --partition=" + shot.partition + "\n";
  if (!shot.mem.empty()) h += "#SBATCH --mem=" + shot.mem + "\n";
  if (!shot.time.empty()) h += "#SBATCH --time=" + shot.time + "\n";
  return h;
}

}  // namespace

std::string frames_script(const Shot& shot, const std::vector<std::vector<int>>& chunks) {
  if (chunks.empty()) throw Error(shot.file + ": shot.frames selects no frame");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Frames of shot '" << shot.name << "' (" << shot.frames << "): " << chunks.size()
    << " array tasks, written by `chiaro farm slurm " << shot.file << "`.\n"
    << "# Each task renders its chunk; existing frames are skipped, so a requeued task does what is missing.\n"
    << sbatch_header(shot, "frames", shot.name + "-frames_%A_%a.log")
    << "#SBATCH --array=0-" << chunks.size() - 1 << "\n"
    << "#SBATCH --cpus-per-task=" << shot.cpus << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --requeue\n"
    << "\n"
    << "CHUNKS=(";
  for (std::size_t i = 0; i < chunks.size(); ++i) s << (i ? " " : "") << frame_spec(chunks[i]);
  s << ")\n"
    << "FRAMES=${CHUNKS[$SLURM_ARRAY_TASK_ID]}\n"
    << "RETRIES=" << shot.retries << "  # after an I/O error (exit 3); bad input (exit 2) is never retried\n"
    << "\n"
    << "try=0\n"
    << "while true; do\n"
    << "  echo \"chiaro-farm: task $SLURM_ARRAY_TASK_ID frames $FRAMES try $try on $(hostname -s) at $(date +%T)\"\n"
    << "  " << shell_quote(program(shot)) << " " << shot.command;
  if (shot.command == "animate") {
    s << " " << shell_quote(shot.pattern);
    if (!shot.config.empty()) s << " --config " << shell_quote(shot.config);
    if (!shot.scene.empty()) s << " --scene " << shell_quote(shot.scene);
  } else {
    s << " " << shell_quote(shot.scene);
    if (!shot.mask.empty()) s << " --mask " << shell_quote(shot.mask);
  }
  if (!shot.size.empty()) s << " --size " << shell_quote(shot.size);
  for (const std::string& a : shot.args) s << " " << shell_quote(a);
  s << " \\\n      --frames \"$FRAMES\" --threads \"$SLURM_CPUS_PER_TASK\" -o " << shell_quote(shot.output) << "\n"
    << "  rc=$?\n"
    << "  echo \"chiaro-farm: exit $rc\"\n"
    << "  if [ \"$rc\" -ne 3 ] || [ \"$try\" -ge \"$RETRIES\" ]; then exit \"$rc\"; fi\n"
    << "  try=$((try + 1))\n"
    << "  sleep $((try * " << shot.retry_delay << "))\n"
    << "done\n";
  return s.str();
}

std::string video_script(const Shot& shot) {
  if (shot.video.empty()) throw Error(shot.file + ": the shot has no [video]");
  const std::vector<int> frames = shot_frames(shot);
  const fs::path video(shot.video);
  // The temporary is next to the video, named by the job: "<dir>/.<stem>.tmp-<job>.mp4".
  const std::string tmp_head = (video.parent_path() / ("." + video.stem().string() + ".tmp-")).string();
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g", shot.fps);
  std::ostringstream t;
  t << "#!/bin/bash\n"
    << "# The video of shot '" << shot.name << "' from its frame files, written by `chiaro farm slurm " << shot.file << "`.\n"
    << "# Submitted with --dependency=afterok:<frames job> --kill-on-invalid-dep=yes: it runs once every\n"
    << "# frame task succeeded, and is cancelled if one fails.\n"
    << sbatch_header(shot, "video", shot.name + "-video_%j.log")
    << "#SBATCH --cpus-per-task=" << shot.cpus << "\n"
    << "#SBATCH --ntasks=1\n"
    << "set -euo pipefail\n"
    << "\n"
    << "TMP=" << shell_quote(tmp_head) << "\"$SLURM_JOB_ID\"" << shell_quote(video.extension().string()) << "\n"
    << "trap 'rm -f \"$TMP\"' EXIT\n"
    << "ffmpeg -nostdin -loglevel error -y -framerate " << fps << " -start_number " << frames.front() << " -i "
    << shell_quote(ffmpeg_pattern(shot.output)) << " \\\n"
    << "    -frames:v " << frames.size() << " -c:v libx264 -pix_fmt yuv420p -f mp4 \"$TMP\"\n"
    << "mv -f \"$TMP\" " << shell_quote(shot.video) << "\n"
    << "echo \"chiaro-farm: video " << shot.video << " (" << frames.size() << " frames)\"\n";
  return t.str();
}

std::vector<QueueEntry> parse_squeue(const std::string& text) {
  std::vector<QueueEntry> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t start = 0;
    for (std::size_t p; (p = line.find('|', start)) != std::string::npos; start = p + 1) f.push_back(line.substr(start, p - start));
    f.push_back(line.substr(start));
    if (f.size() != 4) continue;
    for (std::string& x : f) {
      while (!x.empty() && (x.back() == ' ' || x.back() == '\r')) x.pop_back();
      x.erase(0, x.find_first_not_of(' '));
    }
    if (f[0].empty()) continue;
    out.push_back({f[0], f[1], f[2], f[3]});
  }
  return out;
}

TaskLog parse_task_log(const std::string& text) {
  TaskLog log;
  std::istringstream in(text);
  std::string line;
  const std::string mark = "chiaro-farm: exit ";
  while (std::getline(in, line)) {
    if (line.rfind(mark, 0) != 0) continue;
    const std::string code = line.substr(mark.size());
    if (code.empty() || code.size() > 3 || code.find_first_not_of("0123456789") != std::string::npos) continue;
    ++log.tries;
    log.last_exit = std::stoi(code);
  }
  return log;
}

namespace {

bool parse_uint(const std::string& s, long& v) {
  if (s.empty() || s.size() > 12 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  v = std::stol(s);
  return true;
}

// "123_4" -> (123, {4}); "123_[0-3,7%2]" -> (123, {0,1,2,3,7}); "123" -> (123, {}).
bool parse_job_id(const std::string& id, long& job, std::vector<long>& tasks) {
  const std::size_t us = id.find('_');
  if (!parse_uint(id.substr(0, us), job)) return false;
  if (us == std::string::npos) return true;
  std::string rest = id.substr(us + 1);
  if (!rest.empty() && rest.front() == '[') {
    rest = rest.substr(1, rest.find(']') == std::string::npos ? std::string::npos : rest.find(']') - 1);
  }
  rest = rest.substr(0, rest.find('%'));
  std::istringstream items(rest);
  std::string item;
  while (std::getline(items, item, ',')) {
    const std::size_t dash = item.find('-');
    long a = 0, b = 0;
    if (dash == std::string::npos) {
      if (!parse_uint(item, a)) return false;
      b = a;
    } else if (!parse_uint(item.substr(0, dash), a) || !parse_uint(item.substr(dash + 1), b) || b < a || b - a > 1000000) {
      return false;
    }
    for (long t = a; t <= b; ++t) tasks.push_back(t);
  }
  return true;
}

}  // namespace

std::vector<TaskStatus> shot_status(const Shot& shot, const std::vector<QueueEntry>& queue) {
  const std::vector<std::vector<int>> chunks = split_chunks(shot_frames(shot), shot.chunk);
  const std::string job_name = shot.name + "-frames";
  // The newest queued job of the shot, and its tasks' states.
  long job = -1;
  std::map<long, std::map<long, std::string>> states;  // job -> task -> state
  for (const QueueEntry& e : queue) {
    if (e.name != job_name) continue;
    long j = 0;
    std::vector<long> tasks;
    if (!parse_job_id(e.id, j, tasks)) continue;
    job = std::max(job, j);
    for (long t : tasks) states[j][t] = lower(e.state);
  }
  // The logs: <name>-frames_<job>_<task>.log.
  std::map<long, std::map<long, fs::path>> logs;
  std::error_code ec;
  const std::string prefix = job_name + "_";
  for (fs::directory_iterator it(fs::path(shot.dir) / shot.logs, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.rfind(prefix, 0) != 0 || it->path().extension() != ".log") continue;
    const std::string id = n.substr(prefix.size(), n.size() - prefix.size() - 4);
    long j = 0;
    std::vector<long> t;
    if (parse_job_id(id, j, t) && t.size() == 1) logs[j][t[0]] = it->path();
  }
  if (job < 0 && !logs.empty()) job = logs.rbegin()->first;

  std::vector<TaskStatus> out;
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    TaskStatus t;
    t.task = int(i);
    t.frames = frame_spec(chunks[i]);
    t.total = int(chunks[i].size());
    for (int f : chunks[i]) {
      std::error_code fec;
      if (fs::is_regular_file(fs::path(shot.dir) / frame_path(shot.output, f), fec)) ++t.existing;
    }
    const auto queued = states[job].find(long(i));
    const auto log = logs[job].find(long(i));
    if (queued != states[job].end()) {
      t.state = queued->second;
    } else if (log != logs[job].end()) {
      TaskLog l;
      try {
        l = parse_task_log(read_text_file(log->second.string(), std::size_t(64) << 20));
      } catch (const Error&) {
      }
      if (l.last_exit > 0) {
        t.state = "failed (exit " + std::to_string(l.last_exit) + ")";
      } else if (t.existing == t.total) {
        t.state = "done";
      } else {
        t.state = l.last_exit == 0 ? "incomplete" : "stopped";  // stopped: killed before its exit line
      }
    } else {
      t.state = t.existing == t.total ? "done" : "not started";
    }
    out.push_back(t);
  }
  return out;
}

std::string format_status(const Shot& shot, const std::vector<TaskStatus>& tasks, const std::vector<QueueEntry>& queue) {
  int existing = 0, total = 0;
  std::vector<int> missing;
  const std::vector<int> frames = shot_frames(shot);
  for (int f : frames) {
    std::error_code ec;
    if (fs::is_regular_file(fs::path(shot.dir) / frame_path(shot.output, f), ec)) {
      ++existing;
    } else {
      missing.push_back(f);
    }
    ++total;
  }
  std::ostringstream s;
  s << "shot " << shot.name << ": " << existing << " of " << total << " frames exist";
  if (!missing.empty()) s << "; missing " << frame_spec(missing);
  s << "\n";
  for (const TaskStatus& t : tasks) {
    s << "task " << t.task << " (frames " << t.frames << "): " << t.state << ", " << t.existing << "/" << t.total
      << " frames\n";
  }
  if (!shot.video.empty()) {
    std::string state;
    for (const QueueEntry& e : queue) {
      if (e.name == shot.name + "-video") state = lower(e.state) + (e.reason.empty() || e.reason == "None" ? "" : " (" + e.reason + ")");
    }
    std::error_code ec;
    if (state.empty()) state = fs::is_regular_file(fs::path(shot.dir) / shot.video, ec) ? "done" : "not queued";
    s << "video " << shot.video << ": " << state << "\n";
  }
  return s.str();
}

}  // namespace chiaro::farm
