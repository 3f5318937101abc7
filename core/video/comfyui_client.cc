#include "core/video/comfyui_client.h"

#include <cctype>
#include <cstdio>
#include <thread>

#include "core/net/http_client.h"

namespace swan::video {
namespace {

std::string Excerpt(const std::string& text) {
  constexpr std::size_t kMax = 400;
  return text.size() <= kMax ? text : text.substr(0, kMax) + "...";
}

std::string Escape(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

// "node 12 (UNETLoader): Value not in list: unet_name: 'x.safetensors' not in [...]"
std::string DescribeNodeErrors(const nlohmann::json& body) {
  std::string out;
  if (body.contains("error") && body["error"].is_object()) {
    out = body["error"].value("message", "");
    const std::string details = body["error"].value("details", "");
    if (!details.empty()) out += " (" + details + ")";
  }
  if (body.contains("node_errors") && body["node_errors"].is_object()) {
    for (const auto& [node, info] : body["node_errors"].items()) {
      out += "; node " + node;
      if (info.is_object() && info.contains("class_type")) {
        out += " (" + info["class_type"].get<std::string>() + ")";
      }
      if (info.is_object() && info.contains("errors") && info["errors"].is_array()) {
        for (const auto& e : info["errors"]) {
          if (!e.is_object()) continue;
          out += ": " + e.value("message", std::string("error"));
          const std::string details = e.value("details", "");
          if (!details.empty()) out += ": " + details;
        }
      }
    }
  }
  return out;
}

}  // namespace

ComfyClient::ComfyClient(ComfyServer server) : server_(std::move(server)) {
  while (!server_.url.empty() && server_.url.back() == '/') server_.url.pop_back();
  client_id_ = "swan-studio";
}

std::string ComfyClient::Url(const std::string& path) const { return server_.url + path; }

Expected<std::string> ComfyClient::Queue(const nlohmann::json& graph) {
  HttpRequest request;
  request.method = "POST";
  request.url = Url("/prompt");
  request.timeout_s = server_.request_timeout_s;
  request.headers = {{"Content-Type", "application/json"}};
  request.body = nlohmann::json{{"prompt", graph}, {"client_id", client_id_}}.dump();
  auto response = SendHttp(request);
  if (!response) {
    return MakeError(ErrorCode::kNetwork,
                     "the ComfyUI server is not reachable (" + response.error().message +
                         "); start ComfyUI there, set --video.comfy-url, or use "
                         "--video.backend=studio");
  }
  const auto body = nlohmann::json::parse(response->body, nullptr, false);
  if (response->status == 400) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "ComfyUI at " + server_.url + " rejected the workflow: " +
                         (body.is_object() ? DescribeNodeErrors(body) : Excerpt(response->body)) +
                         ". Install the missing model files or custom nodes on the server");
  }
  if (response->status < 200 || response->status >= 300 || !body.is_object() ||
      !body.contains("prompt_id") || !body["prompt_id"].is_string()) {
    return MakeError(ErrorCode::kNetwork, "ComfyUI at " + server_.url + " answered /prompt with HTTP " +
                                              std::to_string(response->status) + ": " +
                                              Excerpt(response->body));
  }
  return body["prompt_id"].get<std::string>();
}

void ComfyClient::Interrupt() {
  HttpRequest request;
  request.method = "POST";
  request.url = Url("/interrupt");
  request.timeout_s = 10;
  request.headers = {{"Content-Type", "application/json"}};
  request.body = "{}";
  (void)SendHttp(request);
}

Expected<nlohmann::json> ComfyClient::Wait(const std::string& prompt_id, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  HttpRequest request;
  request.url = Url("/history/" + Escape(prompt_id));
  request.timeout_s = server_.request_timeout_s;
  for (;;) {
    if (progress.IsCancelled()) {
      Interrupt();
      return MakeError(ErrorCode::kCancelled, "cancelled by the user (ComfyUI was interrupted)");
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > server_.job_timeout_s) {
      Interrupt();
      return MakeError(ErrorCode::kNetwork,
                       "ComfyUI did not finish within " + std::to_string(server_.job_timeout_s) +
                           " s; raise --video.comfy-job-timeout-s or check the server's queue");
    }
    auto response = SendHttp(request);
    if (!response) return tl::unexpected<Error>(response.error().WithContext("polling ComfyUI"));
    const auto body = nlohmann::json::parse(response->body, nullptr, false);
    if (response->status == 200 && body.is_object() && body.contains(prompt_id)) {
      const auto& entry = body[prompt_id];
      if (entry.contains("status") && entry["status"].is_object() &&
          entry["status"].value("status_str", "") == "error") {
        std::string why;
        if (entry["status"].contains("messages") && entry["status"]["messages"].is_array()) {
          for (const auto& m : entry["status"]["messages"]) {
            if (m.is_array() && m.size() == 2 && m[0] == "execution_error" && m[1].is_object()) {
              why = m[1].value("node_type", std::string("a node")) + ": " +
                    m[1].value("exception_message", std::string("failed"));
            }
          }
        }
        return MakeError(ErrorCode::kNetwork, "the ComfyUI workflow failed on the server" +
                                                  (why.empty() ? std::string() : " (" + why + ")"));
      }
      if (entry.contains("outputs") && entry["outputs"].is_object()) return entry["outputs"];
    } else if (response->status != 200) {
      return MakeError(ErrorCode::kNetwork, "ComfyUI answered /history with HTTP " +
                                                std::to_string(response->status));
    }
    progress.Report(elapsed / (elapsed + 60.0),
                    "waiting for ComfyUI (" + std::to_string(static_cast<int>(elapsed)) + " s)");
    std::this_thread::sleep_for(std::chrono::duration<double>(server_.poll_interval_s));
  }
}

Expected<std::string> ComfyClient::Download(const ComfyFile& file) {
  HttpRequest request;
  request.url = Url("/view?filename=" + Escape(file.filename) + "&subfolder=" +
                    Escape(file.subfolder) + "&type=" + Escape(file.type));
  request.timeout_s = server_.request_timeout_s;
  auto response = SendHttp(request);
  if (!response) return tl::unexpected<Error>(response.error());
  if (response->status != 200 || response->body.empty()) {
    return MakeError(ErrorCode::kNetwork, "ComfyUI could not send its output '" + file.filename +
                                              "' (HTTP " + std::to_string(response->status) + ")");
  }
  return std::move(response->body);
}

Expected<std::string> ComfyClient::UploadImage(const std::string& png_bytes,
                                               const std::string& filename) {
  HttpRequest request;
  request.method = "POST";
  request.url = Url("/upload/image");
  request.timeout_s = server_.request_timeout_s;
  request.multipart = {{"image", filename, "image/png", png_bytes}, {"overwrite", "", "", "true"}};
  auto response = SendHttp(request);
  if (!response) return tl::unexpected<Error>(response.error());
  const auto body = nlohmann::json::parse(response->body, nullptr, false);
  if (response->status != 200 || !body.is_object() || !body.contains("name") ||
      !body["name"].is_string()) {
    return MakeError(ErrorCode::kNetwork, "ComfyUI did not accept the start frame upload (HTTP " +
                                              std::to_string(response->status) + "): " +
                                              Excerpt(response->body));
  }
  std::string name = body["name"].get<std::string>();
  const std::string subfolder = body.value("subfolder", "");
  return subfolder.empty() ? name : subfolder + "/" + name;
}

Expected<ComfyFile> FindComfyOutput(const nlohmann::json& outputs,
                                    const std::vector<std::string>& extensions) {
  if (outputs.is_object()) {
    for (const auto& [node, output] : outputs.items()) {
      if (!output.is_object()) continue;
      for (const char* list : {"images", "gifs", "videos", "video"}) {
        if (!output.contains(list) || !output[list].is_array()) continue;
        for (const auto& f : output[list]) {
          if (!f.is_object() || !f.contains("filename") || !f["filename"].is_string()) continue;
          const std::string name = f["filename"].get<std::string>();
          for (const auto& ext : extensions) {
            if (name.size() >= ext.size() && name.ends_with(ext)) {
              return ComfyFile{name, f.value("subfolder", ""), f.value("type", "output")};
            }
          }
        }
      }
    }
  }
  std::string wanted;
  for (const auto& ext : extensions) wanted += (wanted.empty() ? "" : " or ") + ext;
  return MakeError(ErrorCode::kNotFound,
                   "the ComfyUI workflow finished but wrote no " + wanted + " output");
}

}  // namespace swan::video
