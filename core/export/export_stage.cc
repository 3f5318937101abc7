#include "core/export/export_stage.h"

namespace swan::export_ {

pipeline::StageDefinition ExportStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "export";
  stage.title = "Export";
  stage.doc = "Crazyflie, Crazyswarm2, Skybrush .skyc and CSV show files";
  stage.inputs = {"safety"};
  return stage;
}

}  // namespace swan::export_
