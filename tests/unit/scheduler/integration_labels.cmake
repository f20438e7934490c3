# Read by ctest after the discovered scheduler tests: the tests that run the Khronos glTF
# Validator (node + npm package) are integration tests, not unit tests.
set_tests_properties(Tiles3dIntegration.GltfValidatorAcceptsEveryGlb PROPERTIES
    LABELS "integration;scheduler")
set_tests_properties(
    GlbCompressionIntegration.ReferenceDecoderRestoresTheQuantisedBytesAndValidatorAccepts
    PROPERTIES LABELS "integration;scheduler")
