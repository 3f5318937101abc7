#include "core/export/light_program.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/common/text_lines.h"

namespace swan::export_ {
namespace {

enum Op : std::uint8_t {
  kEnd = 0x00,
  kNop = 0x01,
  kSleep = 0x02,
  kWaitUntil = 0x03,
  kSetColor = 0x04,
  kSetGray = 0x05,
  kSetBlack = 0x06,
  kSetWhite = 0x07,
  kFadeToColor = 0x08,
  kFadeToGray = 0x09,
  kFadeToBlack = 0x0A,
  kFadeToWhite = 0x0B,
  kLoopBegin = 0x0C,
  kLoopEnd = 0x0D,
  kResetClock = 0x0E,
  kSetColorFromChannels = 0x10,
  kFadeToColorFromChannels = 0x11,
  kJump = 0x12,
  kTriggeredJump = 0x13,
  kSetPyro = 0x14,
  kSetPyroAll = 0x15,
};

// varuint values are below 2^28 (four 7-bit groups).
constexpr int kMaxVarUintBytes = 4;

void AppendVarUint(std::vector<std::uint8_t>& out, std::uint32_t v) {
  do {
    std::uint8_t byte = v & 0x7F;
    v >>= 7;
    if (v != 0) byte |= 0x80;
    out.push_back(byte);
  } while (v != 0);
}

bool IsGray(const Rgb& c) { return c[0] == c[1] && c[1] == c[2]; }

void AppendSet(std::vector<std::uint8_t>& out, const Rgb& c, std::uint32_t frames) {
  if (c == Rgb{0, 0, 0}) {
    out.push_back(kSetBlack);
  } else if (c == Rgb{255, 255, 255}) {
    out.push_back(kSetWhite);
  } else if (IsGray(c)) {
    out.push_back(kSetGray);
    out.push_back(c[0]);
  } else {
    out.push_back(kSetColor);
    out.insert(out.end(), c.begin(), c.end());
  }
  AppendVarUint(out, frames);
}

void AppendFade(std::vector<std::uint8_t>& out, const Rgb& c, std::uint32_t frames) {
  if (c == Rgb{0, 0, 0}) {
    out.push_back(kFadeToBlack);
  } else if (c == Rgb{255, 255, 255}) {
    out.push_back(kFadeToWhite);
  } else if (IsGray(c)) {
    out.push_back(kFadeToGray);
    out.push_back(c[0]);
  } else {
    out.push_back(kFadeToColor);
    out.insert(out.end(), c.begin(), c.end());
  }
  AppendVarUint(out, frames);
}

Error CorruptLight(std::size_t offset, const std::string& what) {
  return Error{ErrorCode::kCorruptData, "light program: " + what + " at byte offset " +
                                            std::to_string(offset) +
                                            "; the bytes are not valid Skybrush light bytecode"};
}

// Appends a keyframe, dropping exact repeats of the last one.
void PushKey(LedTrack& track, double t, const Rgb& rgb) {
  if (!track.keyframes.empty()) {
    const LedKeyframe& last = track.keyframes.back();
    if (last.time_s == t && last.rgb == rgb) return;
  }
  track.keyframes.push_back(LedKeyframe{t, rgb});
}

std::string Hex6(const Rgb& c) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "0x00%02X%02X%02X", c[0], c[1], c[2]);
  return buffer;
}

std::string Seconds(double t) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3f", t);
  return buffer;
}

Rgb Lerp(const Rgb& a, const Rgb& b, double u) {
  Rgb out;
  for (std::size_t c = 0; c < 3; ++c) {
    out[c] = static_cast<std::uint8_t>(std::lround(a[c] + (b[c] - a[c]) * u));
  }
  return out;
}

}  // namespace

std::vector<LightKey> SimplifyLedTrack(const LedTrack& leds, double end_s, int tolerance_levels) {
  const int last_frame =
      std::max(0, static_cast<int>(std::ceil(std::max(0.0, end_s) * kLightFramesPerSecond - 1e-9)));
  std::vector<std::array<double, 3>> samples(static_cast<std::size_t>(last_frame) + 1);
  for (int f = 0; f <= last_frame; ++f) {
    const Rgb c = leds.ColourAt(f * kLightFrameS);
    for (std::size_t k = 0; k < 3; ++k) samples[static_cast<std::size_t>(f)][k] = c[k];
  }
  // Cone (slope-interval) greedy fit: each segment starts at the previous key and is extended
  // while a straight line within (tolerance - 0.5) of every sample exists; the end value is the
  // middle slope rounded to an integer, which costs at most the remaining 0.5 level.
  const double tol = std::max(1, tolerance_levels) - 0.5;
  std::vector<LightKey> keys;
  std::array<double, 3> start = samples[0];
  keys.push_back(LightKey{0, leds.ColourAt(0.0)});
  int a = 0;
  while (a < last_frame) {
    std::array<double, 3> lo;
    std::array<double, 3> hi;
    lo.fill(-std::numeric_limits<double>::infinity());
    hi.fill(std::numeric_limits<double>::infinity());
    std::array<double, 3> best_lo = lo;
    std::array<double, 3> best_hi = hi;
    int best_end = a + 1;
    for (int f = a + 1; f <= last_frame; ++f) {
      const double d = f - a;
      bool ok = true;
      std::array<double, 3> new_lo;
      std::array<double, 3> new_hi;
      for (std::size_t c = 0; c < 3; ++c) {
        new_lo[c] = std::max(lo[c], (samples[static_cast<std::size_t>(f)][c] - tol - start[c]) / d);
        new_hi[c] = std::min(hi[c], (samples[static_cast<std::size_t>(f)][c] + tol - start[c]) / d);
        // The end value must also be a colour: some slope of the cone ends inside [0, 255].
        if (std::max(new_lo[c], -start[c] / d) > std::min(new_hi[c], (255.0 - start[c]) / d)) {
          ok = false;
        }
      }
      if (!ok) break;
      lo = new_lo;
      hi = new_hi;
      best_lo = lo;
      best_hi = hi;
      best_end = f;
    }
    LightKey key;
    key.frame = best_end;
    const double d = best_end - a;
    for (std::size_t c = 0; c < 3; ++c) {
      // The middle slope, moved into the range that ends inside [0, 255] when that range meets
      // the cone, so that clamping the end value cannot push the line out of the tolerance.
      double slope = 0.5 * (best_lo[c] + best_hi[c]);
      const double lo_in = std::max(best_lo[c], (0.0 - start[c]) / d);
      const double hi_in = std::min(best_hi[c], (255.0 - start[c]) / d);
      if (lo_in <= hi_in) slope = std::clamp(slope, lo_in, hi_in);
      const double value = std::clamp(std::round(start[c] + slope * d), 0.0, 255.0);
      key.rgb[c] = static_cast<std::uint8_t>(value);
      start[c] = value;
    }
    keys.push_back(key);
    a = best_end;
  }
  return keys;
}

std::vector<std::uint8_t> EncodeLightProgram(std::span<const LightKey> keys) {
  std::vector<std::uint8_t> out;
  if (keys.empty()) {
    out.push_back(kEnd);
    return out;
  }
  Rgb current = keys[0].rgb;
  // The first colour holds until the next key if that key keeps it.
  std::size_t k = 1;
  std::uint32_t hold = 0;
  while (k < keys.size() && keys[k].rgb == current) {
    hold = static_cast<std::uint32_t>(keys[k].frame - keys[0].frame);
    ++k;
  }
  AppendSet(out, current, hold);
  for (; k < keys.size(); ++k) {
    const auto frames = static_cast<std::uint32_t>(keys[k].frame - keys[k - 1].frame);
    if (keys[k].rgb == current) {
      out.push_back(kSleep);
      AppendVarUint(out, frames);
    } else {
      AppendFade(out, keys[k].rgb, frames);
      current = keys[k].rgb;
    }
  }
  out.push_back(kEnd);
  return out;
}

Expected<LedTrack> DecodeLightProgram(std::span<const std::uint8_t> bytes) {
  LedTrack track;
  Rgb current = {0, 0, 0};
  std::uint64_t clock = 0;         // frames
  std::uint64_t clock_origin = 0;  // RESET_CLOCK
  PushKey(track, 0.0, current);
  struct Loop {
    std::size_t body = 0;
    int remaining = 0;  // 0: forever
  };
  std::vector<Loop> loops;
  std::size_t pc = 0;
  const auto read_u8 = [&](std::size_t at) -> Expected<std::uint8_t> {
    if (pc >= bytes.size()) return tl::unexpected(CorruptLight(at, "a truncated command"));
    return bytes[pc++];
  };
  const auto read_varuint = [&](std::size_t at) -> Expected<std::uint32_t> {
    std::uint32_t value = 0;
    for (int i = 0; i < kMaxVarUintBytes; ++i) {
      if (pc >= bytes.size()) return tl::unexpected(CorruptLight(at, "a truncated varuint"));
      const std::uint8_t byte = bytes[pc++];
      value |= static_cast<std::uint32_t>(byte & 0x7F) << (7 * i);
      if ((byte & 0x80) == 0) return value;
    }
    return tl::unexpected(CorruptLight(at, "a varuint longer than 4 bytes"));
  };
  const auto time_of = [](std::uint64_t frames) {
    return static_cast<double>(frames) * kLightFrameS;
  };
  // A clock beyond this (about 8.5 years) only comes from hostile input.
  constexpr std::uint64_t kMaxClock = std::uint64_t{1} << 34;
  const auto set = [&](const Rgb& c, std::uint32_t frames) {
    PushKey(track, time_of(clock), current);
    current = c;
    PushKey(track, time_of(clock), current);
    clock += frames;
  };
  const auto fade = [&](const Rgb& c, std::uint32_t frames) {
    PushKey(track, time_of(clock), current);
    clock += frames;
    current = c;
    PushKey(track, time_of(clock), current);
  };
  for (int steps = 0; steps < kMaxLightSteps && pc < bytes.size() && clock < kMaxClock; ++steps) {
    const std::size_t at = pc;
    const std::uint8_t op = bytes[pc++];
    switch (op) {
      case kEnd:
        return track;
      case kNop:
        break;
      case kSleep: {
        auto d = read_varuint(at);
        if (!d) return tl::unexpected(d.error());
        clock += *d;
        break;
      }
      case kWaitUntil: {
        auto ts = read_varuint(at);
        if (!ts) return tl::unexpected(ts.error());
        clock = std::max(clock, clock_origin + *ts);
        break;
      }
      case kSetColor:
      case kFadeToColor: {
        Rgb c;
        for (auto& v : c) {
          auto b = read_u8(at);
          if (!b) return tl::unexpected(b.error());
          v = *b;
        }
        auto d = read_varuint(at);
        if (!d) return tl::unexpected(d.error());
        op == kSetColor ? set(c, *d) : fade(c, *d);
        break;
      }
      case kSetGray:
      case kFadeToGray: {
        auto v = read_u8(at);
        if (!v) return tl::unexpected(v.error());
        auto d = read_varuint(at);
        if (!d) return tl::unexpected(d.error());
        op == kSetGray ? set(Rgb{*v, *v, *v}, *d) : fade(Rgb{*v, *v, *v}, *d);
        break;
      }
      case kSetBlack:
      case kSetWhite:
      case kFadeToBlack:
      case kFadeToWhite: {
        auto d = read_varuint(at);
        if (!d) return tl::unexpected(d.error());
        const std::uint8_t v = (op == kSetWhite || op == kFadeToWhite) ? 255 : 0;
        (op == kSetBlack || op == kSetWhite) ? set(Rgb{v, v, v}, *d) : fade(Rgb{v, v, v}, *d);
        break;
      }
      case kLoopBegin: {
        auto n = read_u8(at);
        if (!n) return tl::unexpected(n.error());
        loops.push_back(Loop{pc, *n});
        break;
      }
      case kLoopEnd: {
        if (loops.empty()) return tl::unexpected(CorruptLight(at, "LOOP_END without LOOP_BEGIN"));
        Loop& loop = loops.back();
        if (loop.remaining == 0 || --loop.remaining > 0) {
          pc = loop.body;
        } else {
          loops.pop_back();
        }
        break;
      }
      case kResetClock:
        clock_origin = clock;
        break;
      case kSetColorFromChannels:
      case kFadeToColorFromChannels: {
        // Signal channels are not driven in an exported show: the colour is black.
        for (int i = 0; i < 3; ++i) {
          if (auto ch = read_u8(at); !ch) return tl::unexpected(ch.error());
        }
        auto d = read_varuint(at);
        if (!d) return tl::unexpected(d.error());
        op == kSetColorFromChannels ? set(Rgb{0, 0, 0}, *d) : fade(Rgb{0, 0, 0}, *d);
        break;
      }
      case kJump: {
        auto addr = read_varuint(at);
        if (!addr) return tl::unexpected(addr.error());
        if (*addr >= bytes.size()) {
          return tl::unexpected(CorruptLight(at, "a JUMP beyond the end of the program"));
        }
        pc = *addr;
        break;
      }
      case kTriggeredJump: {
        if (auto params = read_u8(at); !params) return tl::unexpected(params.error());
        if (auto addr = read_varuint(at); !addr) return tl::unexpected(addr.error());
        break;
      }
      case kSetPyro:
      case kSetPyroAll: {
        if (auto v = read_u8(at); !v) return tl::unexpected(v.error());
        break;
      }
      default:
        return tl::unexpected(CorruptLight(at, "unknown opcode " + std::to_string(op)));
    }
  }
  return track;
}

std::string EncodeStockLedSchedule(std::span<const LightKey> keys) {
  std::string out =
      "# LED schedule for stock Crazyflie firmware (LED ring deck): write each parameter at "
      "show time t_s; ring.fadeColor starts a linear fade lasting ring.fadeTime\n"
      "t_s,param,type,value\n"
      "0.000,ring.effect,u8,14\n";
  if (keys.empty()) return out;
  const auto fade = [&](double t, double fade_s, const Rgb& c) {
    out += Seconds(t) + ",ring.fadeTime,float," + Seconds(fade_s) + "\n";
    out += Seconds(t) + ",ring.fadeColor,u32," + Hex6(c) + "\n";
  };
  fade(0.0, 0.0, keys[0].rgb);
  for (std::size_t k = 1; k < keys.size(); ++k) {
    if (keys[k].rgb == keys[k - 1].rgb) continue;
    const double t = keys[k - 1].frame * kLightFrameS;
    fade(t, (keys[k].frame - keys[k - 1].frame) * kLightFrameS, keys[k].rgb);
  }
  return out;
}

Expected<LedTrack> DecodeStockLedSchedule(std::string_view text) {
  LedTrack track;
  PushKey(track, 0.0, Rgb{0, 0, 0});
  Rgb from = {0, 0, 0};
  Rgb to = {0, 0, 0};
  double fade_begin = 0.0;
  double fade_end = 0.0;
  double fade_time = 0.0;
  double last_t = 0.0;
  bool header = false;
  int line_number = 0;
  const auto colour_at = [&](double t) {
    if (t >= fade_end || fade_end <= fade_begin) return to;
    return Lerp(from, to, (t - fade_begin) / (fade_end - fade_begin));
  };
  const auto fail = [&](const std::string& what) {
    return MakeError(ErrorCode::kCorruptData,
                     "LED schedule line " + std::to_string(line_number) + ": " + what);
  };
  auto read = ForEachLine(text, [&](int number, std::string_view line) -> Expected<void> {
    line_number = number;
    if (line.empty() || line[0] == '#') return {};
    if (!header) {
      if (line != "t_s,param,type,value") return fail("expected the header t_s,param,type,value");
      header = true;
      return {};
    }
    std::array<std::string_view, 4> fields;
    std::size_t start = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const std::size_t comma = line.find(',', start);
      if ((i < 3) == (comma == std::string_view::npos)) return fail("expected 4 fields");
      fields[i] =
          line.substr(start, comma == std::string_view::npos ? line.size() - start : comma - start);
      start = comma + 1;
    }
    double t = 0.0;
    {
      const auto r = std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), t);
      if (r.ec != std::errc() || r.ptr != fields[0].data() + fields[0].size() ||
          !std::isfinite(t) || t < 0.0 || t > 1e7) {
        return fail("the time is not a number in [0, 1e7]");
      }
    }
    if (t < last_t) return fail("times decrease");
    last_t = t;
    const std::string_view value = fields[3];
    if (fields[1] == "ring.effect") {
      if (fields[2] != "u8" || value != "14")
        return fail("ring.effect must be u8 14 (fade colour)");
    } else if (fields[1] == "ring.fadeTime") {
      if (fields[2] != "float") return fail("ring.fadeTime must be a float");
      const auto r = std::from_chars(value.data(), value.data() + value.size(), fade_time);
      if (r.ec != std::errc() || r.ptr != value.data() + value.size() ||
          !std::isfinite(fade_time) || fade_time < 0.0 || fade_time > 1e7) {
        return fail("ring.fadeTime is not a number in [0, 1e7]");
      }
    } else if (fields[1] == "ring.fadeColor") {
      if (fields[2] != "u32" || value.size() != 10 || value.substr(0, 4) != "0x00") {
        return fail("ring.fadeColor must be u32 0x00RRGGBB");
      }
      std::uint32_t rgb = 0;
      const auto r = std::from_chars(value.data() + 4, value.data() + value.size(), rgb, 16);
      if (r.ec != std::errc() || r.ptr != value.data() + value.size()) {
        return fail("ring.fadeColor is not hexadecimal");
      }
      const Rgb current = colour_at(t);
      // A fade interrupted before its end: the keyframes after t never played.
      while (!track.keyframes.empty() && track.keyframes.back().time_s > t)
        track.keyframes.pop_back();
      PushKey(track, t, current);
      from = current;
      to = Rgb{static_cast<std::uint8_t>(rgb >> 16), static_cast<std::uint8_t>(rgb >> 8),
               static_cast<std::uint8_t>(rgb)};
      fade_begin = t;
      fade_end = t + fade_time;
      PushKey(track, fade_end, to);
    } else {
      return fail("unknown parameter '" + std::string(fields[1]) + "'");
    }
    return {};
  });
  if (!read) return tl::unexpected(read.error());
  if (!header) return MakeError(ErrorCode::kCorruptData, "LED schedule: no header line");
  return track;
}

ColourError MaxColourError(const LedTrack& a, const LedTrack& b, double end_s) {
  ColourError worst;
  const int last_frame =
      std::max(0, static_cast<int>(std::ceil(std::max(0.0, end_s) * kLightFramesPerSecond - 1e-9)));
  for (int f = 0; f <= last_frame; ++f) {
    const double t = f * kLightFrameS;
    const Rgb ca = a.ColourAt(t);
    const Rgb cb = b.ColourAt(t);
    for (std::size_t c = 0; c < 3; ++c) {
      const int e = std::abs(ca[c] - cb[c]);
      if (e > worst.levels) worst = ColourError{e, t};
    }
  }
  return worst;
}

std::string Base64Encode(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

Expected<std::vector<std::uint8_t>> Base64Decode(std::string_view text) {
  const auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  if (text.size() % 4 != 0) {
    return MakeError(ErrorCode::kCorruptData, "base64: the length is not a multiple of 4");
  }
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    int pad = 0;
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      int d = 0;
      if (c == '=' && last && k >= 2) {
        ++pad;
      } else {
        if (pad > 0) return MakeError(ErrorCode::kCorruptData, "base64: data after padding");
        d = value(c);
        if (d < 0) return MakeError(ErrorCode::kCorruptData, "base64: invalid character");
      }
      v = (v << 6) | static_cast<std::uint32_t>(d);
    }
    // Canonical encodings only: the bits below the padding are zero.
    if ((pad == 1 && (v & 0xFF) != 0) || (pad == 2 && (v & 0xFFFF) != 0)) {
      return MakeError(ErrorCode::kCorruptData, "base64: non-zero bits in the padding");
    }
    out.push_back(static_cast<std::uint8_t>(v >> 16));
    if (pad < 2) out.push_back(static_cast<std::uint8_t>(v >> 8));
    if (pad < 1) out.push_back(static_cast<std::uint8_t>(v));
  }
  return out;
}

}  // namespace swan::export_
