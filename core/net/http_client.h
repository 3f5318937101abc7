// A small HTTP client over libcurl for the optional network backends (LLM prompt expansion,
// ComfyUI). Nothing is contacted unless the user configured a server; every request has a
// timeout; responses are untrusted input and are size-limited.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"

namespace swan {

// One part of a multipart/form-data body (file uploads).
struct MultipartPart {
  std::string name;       // form field name
  std::string filename;   // empty for a plain field
  std::string content_type;
  std::string data;
};

struct HttpRequest {
  std::string method = "GET";  // GET or POST
  std::string url;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  // POST as multipart/form-data instead of `body` when non-empty.
  std::vector<MultipartPart> multipart;
  double timeout_s = 30.0;          // whole request
  double connect_timeout_s = 5.0;
  std::size_t max_response_bytes = 64u << 20;
};

struct HttpResponse {
  long status = 0;
  std::string body;
  std::string content_type;
};

// kNetwork when the server cannot be reached, times out, or sends more than max_response_bytes;
// kCancelled when `progress` is cancelled mid-request. A non-2xx status is not an error here: the
// caller decides what it means.
Expected<HttpResponse> SendHttp(const HttpRequest& request, const Progress& progress = {});

}  // namespace swan
