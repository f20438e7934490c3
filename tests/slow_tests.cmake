# Tests that take 8 s or more under ASan+UBSan (clang -O1) on a 2-core machine. They carry the label
# `slow` as well, and the sanitizer run leaves them out: they run big real or generated cities through
# code that the other sanitizer tests already cover on small inputs, and they run in every release
# `make test`. Read by ctest (see citylod_discover_tests).
set(citylod_slow_tests
    Delft.EveryRealFootprintGetsExactlyItsBuilding
    GenCity.ComponentsWithGroundSplitFindTheSameBuildingsOnAMovedGrid
    GenCity.FootprintSplitGivesEveryBuildingItsTilesAndFaces
    Shapes/SimplifyShapes.OutputIsValidAndCloseToTheTruth/dome
    Shapes/SimplifyShapes.OutputIsValidAndCloseToTheTruth/block
    SimplifyBlock.TwiceThePlanesKeepsEveryPlaneAndTheGroundCorners
    SimplifyBlock.AtTwentyPercentNoiseTheDefaultTargetKeepsEveryPlane
    SimplifyBlock.TwiceThePlanesKeepsTheGroundCornersUnderHeavyNoise
    SimplifyTower.AnExplicitTargetIsReachedWithBothPlanes
    SimplifyTower.AnExplicitTargetIsReachedWithBothPlanesUnderNoise
    Files/RealCityJson.DensifiedBuildingsLieOnTheirTruthPlanes/zurich
    FilterGable.WithoutBetaTheRidgeIsRounded
    CityFootprints.PerTileJobsCoverEveryBuildingOnce
    CollapseChunks.TheJoinedMeshIsValidAndAsCloseToTheTruthAsTheWholeCollapse
    CollapseChunks.LodsAreTakenAtTheirTargets
    CollapseChunks.ResultDoesNotDependOnThreadCount)
# Whole parameterized families, as regular expressions. The turned-face checks run the stages that
# EveryStageKeepsAValidMesh already runs under the sanitizers, for a geometric property; together
# they took 91 s of sanitizer test time.
set(citylod_slow_test_patterns
    "OutputTurnsNoFaceOverBeyondTheKnownFolds"
    "FinalOutputsAtTheBenchmarkBudgets"
    # The chunk path on every shape, 18 s under the sanitizers; CollapseChunks.Locked* and
    # CollapseChunks.Progress* run it there.
    "CollapseChunksOnShapes"
    # Seed sweeps: the sanitizers would see the same code with other noise. They keep the first
    # seed of every shape and noise level (with the next pattern, 114 s of sanitizer test time
    # before, 36 s kept).
    "SegmentDormerSeeds[.]EveryTruePlaneWithinOneDegree/noise[0-9]+_seed([2-9]|10)$"
    "StagesOnSyntheticShapes[.]EveryStageKeepsAValidMesh/.*_seed7$"
    # A geometric bound on the segmentation FindsEveryTruePlaneOnce runs on the same buildings.
    "SegmentPlanar[.]SmallPlanesAreNoiseLimitedWithoutRegularization/")
