#!/usr/bin/env bash
# The whole test suite. First the Release build and every ctest test (labels
# unit, golden, bad, realdata), and the derivation unit tests under the JIT;
# then, unless SPLITGRAM_QUICK=1, the asan preset (clang, AddressSanitizer +
# UndefinedBehaviorSanitizer) running the same tests (but the longest, listed
# below) and the fuzz targets for FUZZ_SECONDS each, and the tsan preset
# (built without the LLVM JIT) running the unit tests (among them
# Concurrency.ManyLotsOnAllThreadsMatchOneThread) under ThreadSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2
# The derivation unit tests again with native code for every expression the
# JIT takes (the golden runner compares both engines' bytes on every golden
# file and example; these add the unit tests' own expectations).
SPLITGRAM_ENGINE=jit ctest --test-dir build --output-on-failure -j2 -L unit \
  -R '^(Split|Comp|Transforms|Roofs|Repeat|Stochastic|Limits|Attrs|Lots|FacadeGrid|Determinism|Concurrency|Texture|Texturing|TextureCoordinates|AssetMaterials|ColourLabels|Export|Operations)\.'
if [ "${SPLITGRAM_QUICK:-0}" = 1 ]; then
  exit 0
fi
cmake --preset asan
cmake --build --preset asan
# Every test ran in the Release stage above. Under the sanitizers the tests run
# 5-10x slower, so these stages leave out the longest ones whose code paths
# shorter tests also take (CI has 45 minutes in all):
#  - the two whole-library gates (every shared model extracted, derived and
#    compared; every model widened), twelve minutes under ASan;
#  - the Zurich city library (264 s), the Figure 7 guided search (157 s), the
#    IFC and Easy3D round trips (62-111 s), the scan completion (54 s) and the
#    bundled city block CLI run (44 s): Rotterdam, the other guided tests, the
#    small round trips and PointsComplete take the same code;
#  - 39 of the 61 FlightGear round trips: of the Retail and Industrial families
#    one wide, one combined and one tiny model stay (Retail130x65Combo,
#    Industrial110x185, Industrial10x20), of the generic skyscrapers one, of
#    the towers the two whose footprints are polygons (tower-grey-black,
#    tower-h-striped) and one striped, of the offices three, and one each of
#    the petrol stations and the tecalemit pair; and Helgo_Toilets and
#    Cinema90x54 (40 and 24 s), whose kinds of parts the others have;
#  - the library gate's orchestration tests (a baseline, the report's order
#    under --jobs, 54 s each), the hand-edit gate (39 s) and suggest (47 s):
#    their extraction runs in the round trips, their own logic in Release;
#  - the --instance-nodes twins of the office-grid and L-block recoveries and
#    of the gable house (22-29 s each): the per-terminal ones take the same
#    extraction.
# The long single-threaded twins both sanitizer stages leave out.
twins='^RoundtripLibrary\.ABaselineCatchesARegressionUnderTheThresholds$'
twins+='|^Roundtrip\.HandEditFailsTheGateAndUndoPassesIt$|^ExtractCli\.SuggestWritesDistinctGrammarsAndAContactSheet$'
twins+='|^Sources/Recovered\.InTheMassingFormAndGeneralizesLikeItsSource/(office_grid|l_block)_instances'
twins+='|^Nodes/GableHouse\.ComesBackAsMassingFloorsBaysAndARoofThatGeneralize/PerInstance'
asan_skip='^roundtrip/(library_gate|fzk_haus|easy3d_building|easy3d_house)$|^ResizeWider\.'
asan_skip+='|^City\.ZurichBecomesALibraryAndTheCitiesBuildEachOther$'
asan_skip+='|^Guided\.TargetsChooseTheTerminalsOfTheFigure7Facade$'
asan_skip+='|^PointsRealdata\.CompletionFillsHolesInAScanOfAGrammarsBuilding$'
asan_skip+='|^CliCity\.TheBundledBlockBecomesALibraryAndCityJsonAgain$'
asan_skip+='|^roundtrip/flightgear/Retail(65x55|50x40|75x60dr|90x50|100x55|40x40dr|40x40|75x50|35x35)$'
asan_skip+='|^roundtrip/flightgear/Industrial(150x115|85x160|100x70|130x95|120x90|100x90|55x35|70x75|60x50|50x100|50x75|35x55|70x60)$'
asan_skip+='|^roundtrip/flightgear/generic_skyscraper_0[2-9]$'
asan_skip+='|^roundtrip/flightgear/tower-(blue-white|glass-dark-blue|square-dark)$'
asan_skip+='|^roundtrip/flightgear/Office(15x15|17x17|26x22|30x22)$'
asan_skip+='|^roundtrip/flightgear/(Petrolstation2|tecalemit-ba|Helgo_Toilets|Cinema90x54)$'
asan_skip+='|^RoundtripLibrary\.TheReportsOrderDoesNotDependOnJobs$'
asan_skip+="|$twins"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j2 \
  -E "$asan_skip"
bash tests/fuzz/run.sh build-asan "${FUZZ_SECONDS:-50}"
cmake --preset tsan
cmake --build --preset tsan --target sg_unit_tests splitgram
# The single-threaded long runs (guided search, the city block CLI) and the
# long twins ASan leaves out (the library gate's baseline, the hand-edit gate,
# suggest, the --instance-nodes recoveries) stay out here too; every test that
# runs work on several threads stays in (the library gate's --jobs order test
# among them).
tsan_skip='^fuzz/|^Guided\.TargetsChooseTheTerminalsOfTheFigure7Facade$|^CliCity\.TheBundledBlockBecomesALibraryAndCityJsonAgain$'
tsan_skip+="|$twins"
TSAN_OPTIONS=halt_on_error=1 ctest --test-dir build-tsan -L unit --output-on-failure -j2 -E "$tsan_skip"
