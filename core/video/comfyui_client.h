// A client for a ComfyUI server's HTTP API: queue a workflow (POST /prompt), poll its history
// (GET /history/{id}), upload an input image (POST /upload/image), download outputs
// (GET /view), and interrupt (POST /interrupt) on cancellation or timeout.
//
// The server is untrusted: every answer is validated, and its errors (a missing model, a failed
// node) are turned into messages that say what to fix on the server.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/error.h"
#include "core/common/progress.h"

namespace swan::video {

struct ComfyServer {
  std::string url = "http://127.0.0.1:8188";  // no trailing slash needed
  double request_timeout_s = 60.0;             // one HTTP request (uploads and downloads too)
  double job_timeout_s = 3600.0;               // one queued workflow, queue time included
  double poll_interval_s = 2.0;
};

// A file a workflow wrote, as listed in /history outputs.
struct ComfyFile {
  std::string filename;
  std::string subfolder;
  std::string type = "output";
};

class ComfyClient {
 public:
  explicit ComfyClient(ComfyServer server);

  // The prompt id. kNetwork when unreachable; kInvalidArgument when the server rejects the
  // workflow (the message lists each failing node, e.g. a model file it does not have).
  Expected<std::string> Queue(const nlohmann::json& graph);
  // Waits for `prompt_id` to finish and returns its "outputs" object. kNetwork on a node error
  // (with the server's message) or when job_timeout_s passes; kCancelled (after /interrupt).
  Expected<nlohmann::json> Wait(const std::string& prompt_id, const Progress& progress);
  Expected<std::string> Download(const ComfyFile& file);
  // Uploads PNG bytes as an input image; returns the name to put into a LoadImage node.
  Expected<std::string> UploadImage(const std::string& png_bytes, const std::string& filename);
  void Interrupt();

 private:
  std::string Url(const std::string& path) const;

  ComfyServer server_;
  std::string client_id_;
};

// The first output file whose name ends with one of `extensions` (".mp4", ".png"), searching
// every node's "images", "gifs", "videos" and "video" lists. kNotFound if the workflow wrote none.
Expected<ComfyFile> FindComfyOutput(const nlohmann::json& outputs,
                                    const std::vector<std::string>& extensions);

}  // namespace swan::video
