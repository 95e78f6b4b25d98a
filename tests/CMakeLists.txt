find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB VOLSCENE_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(volscene_tests ${VOLSCENE_TEST_SOURCES})
target_link_libraries(volscene_tests PRIVATE volscene volscene_warnings GTest::gtest_main)
# The DICOM tests write their own series through GDCM.
target_link_libraries(volscene_tests PRIVATE gdcmMSFF)
if(TARGET volscene_viewer)
  target_link_libraries(volscene_tests PRIVATE volscene_viewer)
endif()
# The Text tests measure the font's advance widths with FreeType themselves.
target_link_libraries(volscene_tests PRIVATE PkgConfig::FreeType)
if(TARGET volscene_volpack)
  target_link_libraries(volscene_tests PRIVATE volscene_volpack)
endif()
target_compile_definitions(volscene_tests PRIVATE
  VOLSCENE_CORPUS_DIR="${VOLSCENE_CORPUS_DIR}"
  VOLSCENE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VOLSCENE_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The example-world test reads build/worlds with its generated volumes.
if(TARGET worlds)
  add_dependencies(volscene_tests worlds)
endif()
# Mesa's OSMesa/llvmpipe keep allocations for the process's lifetime.
gtest_discover_tests(volscene_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")

# The embedding example moves the attached clip box of clip-modes.wrl and renders three frames.
add_test(NAME EmbedExample.MovesTheClipBoxAndRendersThreeFrames
  COMMAND volscene_embed_example ${PROJECT_BINARY_DIR}/worlds/clip-modes.wrl Cutter
          ${CMAKE_CURRENT_BINARY_DIR}/embed-frame-)
set_tests_properties(EmbedExample.MovesTheClipBoxAndRendersThreeFrames PROPERTIES
  PASS_REGULAR_EXPRESSION "frame 2: .*clip at x 0.30.*\\(changed\\)"
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")

# Its last line picks the centre pixel: the middle casting's volume, in front of the cut box.
add_test(NAME EmbedExample.PicksTheVolumeAtTheCentre
  COMMAND volscene_embed_example ${PROJECT_BINARY_DIR}/worlds/clip-modes.wrl Cutter
          ${CMAKE_CURRENT_BINARY_DIR}/embed-pick-)
set_tests_properties(EmbedExample.PicksTheVolumeAtTheCentre PROPERTIES
  PASS_REGULAR_EXPRESSION "pick at the centre: volume Volume at distance"
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")

# `volscene check` names each volume a world uses with its format, dims, type and range.
add_test(NAME Check.ReportsTheVolumesAWorldNames
  COMMAND volscene_cli check ${PROJECT_BINARY_DIR}/worlds/example.wrl)
set_tests_properties(Check.ReportsTheVolumesAWorldNames PROPERTIES
  PASS_REGULAR_EXPRESSION "volume data/engine-block.nrrd: NRRD 128x128x128 uint8 spacing 0.015625")

# With no EGL vendor library to load, `render --platform egl` says why there is no context.
if(VOLSCENE_EGL AND EGL_FOUND)
  add_test(NAME Render.SaysWhyEglGivesNoContext
    COMMAND volscene_cli render ${PROJECT_BINARY_DIR}/worlds/example.wrl
            -o ${CMAKE_CURRENT_BINARY_DIR}/no-egl.png --platform egl)
  set_tests_properties(Render.SaysWhyEglGivesNoContext PROPERTIES
    PASS_REGULAR_EXPRESSION "error: EGL: no OpenGL 4.5 core context could be created"
    ENVIRONMENT "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()

# `volscene view` says what it needs when it was built without GLFW or imgui.
if(TARGET volscene_viewer)
  add_test(NAME View.WantsAWorld COMMAND volscene_cli view)
  set_tests_properties(View.WantsAWorld PROPERTIES PASS_REGULAR_EXPRESSION "WORLD is required")
else()
  add_test(NAME View.SaysItWasBuiltWithoutTheViewer COMMAND volscene_cli view world.wrl)
  set_tests_properties(View.SaysItWasBuiltWithoutTheViewer PROPERTIES
    PASS_REGULAR_EXPRESSION "built without the viewer")
endif()
