#include "chiaro/core/frames.h"

#include <algorithm>
#include <cstdio>

#include "chiaro/core/error.h"

namespace chiaro {

namespace {

// Reads an unsigned decimal number at text[pos]; false if there is none.
bool read_int(const std::string& text, std::size_t& pos, long& value) {
  const std::size_t start = pos;
  value = 0;
  while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9' && pos - start < 9) value = value * 10 + (text[pos++] - '0');
  return pos > start;
}

// The frame marker: [begin, end) of a '#' run or of "%0Nd"/"%d", and its width.
bool find_marker(const std::string& t, std::size_t& begin, std::size_t& end, int& width) {
  const std::size_t hash = t.find('#');
  if (hash != std::string::npos) {
    begin = hash;
    end = t.find_first_not_of('#', hash);
    if (end == std::string::npos) end = t.size();
    width = int(end - begin);
    return true;
  }
  for (std::size_t p = t.find('%'); p != std::string::npos; p = t.find('%', p + 1)) {
    std::size_t q = p + 1;
    long w = 0;
    if (q < t.size() && t[q] == '0') ++q;
    read_int(t, q, w);
    if (q < t.size() && t[q] == 'd') {
      begin = p;
      end = q + 1;
      width = int(w);
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<int> parse_frame_spec(const std::string& spec, int first, int last) {
  auto bad = [&](const std::string& why) { return Error("--frames '" + spec + "': " + why); };
  std::vector<int> frames;
  std::size_t pos = 0;
  if (spec.empty()) throw bad("empty frame list");
  while (pos <= spec.size()) {
    long a = 0, b = 0, step = 1;
    if (!read_int(spec, pos, a)) throw bad("expected a frame number at position " + std::to_string(pos + 1));
    b = a;
    if (pos < spec.size() && spec[pos] == '-') {
      ++pos;
      if (!read_int(spec, pos, b)) throw bad("expected the end of a range at position " + std::to_string(pos + 1));
      if (b < a) throw bad("reversed range " + std::to_string(a) + "-" + std::to_string(b));
      if (pos < spec.size() && spec[pos] == 'x') {
        ++pos;
        if (!read_int(spec, pos, step) || step < 1) throw bad("expected a step >= 1 after 'x'");
      }
    }
    long f = a;
    if (f < first) f += (first - a + step - 1) / step * step;  // the first step inside the shot
    for (; f <= std::min<long>(b, last); f += step) frames.push_back(int(f));
    if (pos == spec.size()) break;
    if (spec[pos] != ',') throw bad("unexpected '" + std::string(1, spec[pos]) + "' at position " + std::to_string(pos + 1));
    ++pos;
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  if (frames.empty()) {
    throw bad("no frame inside the shot " + std::to_string(first) + "-" + std::to_string(last));
  }
  return frames;
}

bool has_frame_marker(const std::string& t) {
  std::size_t b, e;
  int w;
  return find_marker(t, b, e, w);
}

void check_frame_template(const std::string& t) {
  if (!has_frame_marker(t)) {
    throw Error("output '" + t + "' has no frame number: mark it with #### (or %04d), e.g. out/mask.####.png");
  }
}

std::string frame_path(const std::string& t, int frame) {
  std::size_t b, e;
  int w;
  if (!find_marker(t, b, e, w)) return t;
  char num[32];
  std::snprintf(num, sizeof num, "%0*d", w, frame);
  return t.substr(0, b) + num + t.substr(e);
}

}  // namespace chiaro
