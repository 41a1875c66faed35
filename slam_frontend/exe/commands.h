// Thin CLI commands: each parses options, calls library functions, writes
// its report. The command table lives in dcslam.cc.
#pragma once

namespace dcslam {

class OptionManager;
struct OrbExtractorOptions;

// Option groups shared by several commands.
void AddExtractionOptions(OptionManager* options, OrbExtractorOptions* orb);

int RunDatabaseCreator(int argc, char** argv);
int RunDatasetValidator(int argc, char** argv);
int RunDocumentationMapperCommand(int argc, char** argv);
int RunLocalizationMapperCommand(int argc, char** argv);
int RunModelAnalyzer(int argc, char** argv);
int RunModelComparer(int argc, char** argv);
int RunModelConverter(int argc, char** argv);
int RunSimulateSurvey(int argc, char** argv);
int RunSyntheticDatabase(int argc, char** argv);
int RunTrajectoryEvaluator(int argc, char** argv);
int RunVocabularyBuilder(int argc, char** argv);

}  // namespace dcslam
