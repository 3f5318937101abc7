// LED programmes for Crazyflies (reference/crazyflie-skybrush-formats.md §4).
//
// Both encodings start from the same simplification of a drone's LedTrack: colour keyframes on
// the 20 ms frame grid of the Skybrush player (50 frames per second), joined by linear fades,
// with every channel within `tolerance_levels` (8-bit levels) of the original at every frame.
//
//  - Skybrush show firmware: the light-program bytecode (§4.2): varuint (LEB128) durations in
//    frames of 20 ms, SET_COLOR / FADE_TO_COLOR / SLEEP ... END, played from show time 0.
//  - Stock firmware: a host-played schedule of LED-ring parameter writes (§4.1), as CSV lines
//    `t_s,param,type,value`: once `ring.effect` = 14 (fade colour), then per keyframe
//    `ring.fadeTime` (float s) followed by `ring.fadeColor` (u32 0x00RRGGBB), whose write starts a
//    linear fade from the current colour.
//
// The decoders execute the programmes the way the players do and return the colour timeline as
// a LedTrack (linear between keyframes, two keyframes at one time for a step), starting black at
// t = 0. They reject malformed input with kCorruptData naming the byte offset or line.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"
#include "core/model/led_track.h"

namespace swan::export_ {

inline constexpr double kLightFrameS = 0.02;
inline constexpr int kLightFramesPerSecond = 50;
// Light-program memory (MEM_TYPE_APP) is 4096 bytes with Skybrush's 4-byte CRC prefix.
inline constexpr std::size_t kMaxLightProgramBytes = 4092;

struct LightKey {
  int frame = 0;  // time = frame * 20 ms
  Rgb rgb = {0, 0, 0};
};

// Keyframes (first at frame 0, frames strictly increasing, last at ceil(end_s * 50)) whose linear
// interpolation stays within `tolerance_levels` (>= 1) of `leds` at every frame in [0, end_s].
std::vector<LightKey> SimplifyLedTrack(const LedTrack& leds, double end_s, int tolerance_levels);

// The bytecode for `keys` (as returned by SimplifyLedTrack), ending with END.
std::vector<std::uint8_t> EncodeLightProgram(std::span<const LightKey> keys);
// Executes bytecode (every opcode of §4.2; loops and jumps bounded by kMaxLightSteps; colour
// channels, pyro and triggers have no effect here) into the colour timeline.
Expected<LedTrack> DecodeLightProgram(std::span<const std::uint8_t> bytes);
inline constexpr int kMaxLightSteps = 1 << 16;

// The stock-firmware schedule for `keys`.
std::string EncodeStockLedSchedule(std::span<const LightKey> keys);
Expected<LedTrack> DecodeStockLedSchedule(std::string_view text);

// The largest per-channel difference between `a` and `b` over frames of [0, end_s], and the
// time of the first frame where it occurs.
struct ColourError {
  int levels = 0;
  double time_s = 0.0;
};
ColourError MaxColourError(const LedTrack& a, const LedTrack& b, double end_s);

// Standard base64 (RFC 4648, with padding), for .skyc light programmes.
std::string Base64Encode(std::span<const std::uint8_t> bytes);
Expected<std::vector<std::uint8_t>> Base64Decode(std::string_view text);

}  // namespace swan::export_
