#pragma once
/// \file base64.h
/// float32 arrays as base64 text (RFC 4648 alphabet, '=' padding): the bytes are each value's IEEE 754
/// single, little-endian (NaN and infinities kept) — what a page decodes with atob() into a Float32Array,
/// and what a log stores in a TEXT column.
#include <string>
#include <vector>

namespace telemetry {

std::string f32_base64(const std::vector<float>& values);
/// False (and *values untouched) when text is not base64 of whole float32 values.
bool f32_unbase64(const std::string& text, std::vector<float>* values);

}  // namespace telemetry
