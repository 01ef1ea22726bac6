# Tests labelled "slow": each cost over ~4 s under AddressSanitizer (build-asan's
# Testing/Temporary/CTestCostData.txt, a clean 2-core CI run). `make check` runs them;
# `make check-asan` leaves them out (-LE "studio|slow") to keep CI inside its budget.
# ctest includes this file after chiaro_tests' discovered tests (TEST_INCLUDE_FILES in
# tests/CMakeLists.txt); a name here that no test has any more is reported, not labelled.
set(chiaro_slow_tests
  CliAnimate.FrameRangesAreByteIdenticalToAFullRun
  CliAnimate.SkipsExistingFramesUnlessOverwrite
  CliComposite.BadInputs
  CliComposite.IndexMaskThirdsComeFromTheirExposures
  CliComposite.SameBitsForAnyThreadCount
  CliExtensions.ImageOutputsInAnyCase
  CliFlags.EveryCommandRunsWithTheFixtureArguments
  CliFlags.NumericFlagsOutOfRangeAreRefusedNamingTheFlag
  CliFlags.ThreadCountsOutsideZeroTo256AreRefusedByEveryCommand
  CliPattern.SameBytesForAnyThreadCount
  CliPattern.WritesPatternMaskLogAndSnapshots
  CliPatternContinue.BadInputsNameTheFileOrFlag
  CliPatternContinue.ConfigAndFlagsOverrideTheFilesParameters
  CliPatternContinue.EqualsTheLibraryAndAnUninterruptedRun
  CliPatternContinue.RegionKeepsTheMaskOutsideTheSameBytes
  CliPatternShot.BadInputNamesTheFlag
  CliPatternShot.FitsThePaintingAndRecordsTheMaskPlane
  CliPatternShot.RenderAppliesTheRecordedPlane
  CliPatternWeight.BadMapsAreRefusedNamingTheFlag
  CliPatternWeight.EqualsTheLibraryIsRecordedAndContinues
  CliProjectFile.PatternSoftenAndAnimateReadOneFile
  CliRender.BadInputExitsTwoAndWritesNothing
  CliRender.CtrlCWritesNoPartialFrame
  CliRender.LightViewFramesTheMaskPlaneAndWritesItsFrame
  CliRender.MaskSequenceFramesSkipExistingAndSameBytes
  CliShot.BadInputNamesTheFlag
  CliSoftObjective.PatternRecordsItsSoftenAndSoftenAloneReproducesTheMask
  CliSoftObjective.SoftenRendersTheMaskThatWasOptimised
  CliSoften.BadInputs
  CliSoften.PatternAndAnimateTakeTheSceneToo
  CliSoften.SceneIsTheSourceOfSunAndPlane
  CliSoften.WritesMaskAndLayers
  OptimizerStop.AbandonedIterationsChangeNoByte
  PatternLock.LockedInstancesSurvive200IterationsBitIdentical
  PatternLock.SameBytesForOneAndTwoThreads
  PatternLock.UnlockedEverywhereIsTheSameAsNoLocks
  PatternMerge.ConvergesFasterOnBlackAndWhiteOverSeeds
  PatternVersions.Version2LoadsContinuesAndRendersAsBefore
  RenderAov.HalfExrKeepsDepthNormalsAndGoboUvFloat
  Shade.CliShadeAndPaint
  StudioExamples.EveryExampleLogReplaysAndItsOwnLogReplaysToTheSameFiles
  StudioMaterial.AProjectWithSeveralInterpolativeObjectsReopensOnThePaintedOne
  StudioMaterial.RenderAppliesTheDocumentsHsvStepWhenItNamesNone
  StudioMaterial.ReplayedBrightnessEqualsPaintOfTheExportedStrokes
  StudioMaterial.SavedRenderingEqualsShadeOfTheSameFiles
  StudioModel.ExportsEqualTheCliOutputsForTheProjectFiles
)
if(NOT DEFINED chiaro_tests_TESTS)  # chiaro_tests not built yet
  return()
endif()
foreach(_name IN LISTS chiaro_slow_tests)
  list(FIND chiaro_tests_TESTS "${_name}" _at)
  if(_at GREATER -1)
    set_tests_properties(${_name} PROPERTIES LABELS slow)
  else()
    message(WARNING "tests/slow_tests.cmake: no test ${_name} (renamed or removed?)")
  endif()
endforeach()
