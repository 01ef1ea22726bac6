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

// Reads an unsigned decimal number at text[pos] into `value`; `digits` is set to its text.
// False if there is none. Values past kMaxFrameNumber stay above it (no overflow).
bool read_frame_number(const std::string& text, std::size_t& pos, long& value, std::string& digits) {
  const std::size_t start = pos;
  value = 0;
  while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') {
    if (value <= kMaxFrameNumber) value = value * 10 + (text[pos] - '0');
    ++pos;
  }
  digits = text.substr(start, pos - start);
  return pos > start;
}

}  // namespace

std::vector<int> parse_frame_spec(const std::string& spec, int first, int last, const std::string& name) {
  auto bad = [&](const std::string& why) { return Error(name + " '" + spec + "': " + why); };
  struct Item {
    long a, b, step;
  };
  std::vector<Item> items;
  std::size_t pos = 0;
  if (spec.empty()) throw bad("empty frame list");
  auto number = [&](long& v, const std::string& what) {
    std::string digits;
    if (!read_frame_number(spec, pos, v, digits)) throw bad("expected " + what + " at position " + std::to_string(pos + 1));
    if (v > kMaxFrameNumber) {
      throw bad("frame number " + digits + " is too large (at most " + std::to_string(kMaxFrameNumber) + ")");
    }
  };
  while (pos <= spec.size()) {
    Item it{0, 0, 1};
    number(it.a, "a frame number");
    it.b = it.a;
    if (pos < spec.size() && spec[pos] == '-') {
      ++pos;
      number(it.b, "the end of a range");
      if (it.b < it.a) throw bad("reversed range " + std::to_string(it.a) + "-" + std::to_string(it.b));
      if (pos < spec.size() && spec[pos] == 'x') {
        ++pos;
        std::string digits;
        if (!read_frame_number(spec, pos, it.step, digits) || it.step < 1) throw bad("expected a step >= 1 after 'x'");
        if (it.step > kMaxFrameNumber) {
          throw bad("step " + digits + " is too large (at most " + std::to_string(kMaxFrameNumber) + ")");
        }
      }
    }
    items.push_back(it);
    if (pos == spec.size()) break;
    if (spec[pos] != ',') throw bad("unexpected '" + std::string(1, spec[pos]) + "' at position " + std::to_string(pos + 1));
    ++pos;
  }
  // Count before building the list: a typo like 1-99999999 must not take seconds and
  // hundreds of MB before it is refused.
  long total = 0;
  for (Item& it : items) {
    if (it.a < first) it.a += (first - it.a + it.step - 1) / it.step * it.step;  // the first step inside the shot
    it.b = std::min<long>(it.b, last);
    if (it.a <= it.b) total += (it.b - it.a) / it.step + 1;
    if (total > kMaxFrames) {
      throw bad("too many frames (more than " + std::to_string(kMaxFrames) + " in one run): split the range");
    }
  }
  std::vector<int> frames;
  frames.reserve(std::size_t(total));
  for (const Item& it : items) {
    for (long f = it.a; f <= it.b; f += it.step) frames.push_back(int(f));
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
