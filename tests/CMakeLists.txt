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
            -o ${CMAKE_CURRENT_BINARY_DIR}/no-egl.png --platform egl --method raycast)
  set_tests_properties(Render.SaysWhyEglGivesNoContext PROPERTIES
    PASS_REGULAR_EXPRESSION "example.wrl: error: EGL: no OpenGL 4.5 core context could be created"
    ENVIRONMENT "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()

# `--method auto`, the default, says what it chose and why: on OSMesa's llvmpipe, cpuraycast.
add_test(NAME Render.AutoSaysItChoseCpuraycastOnLlvmpipe
  COMMAND volscene_cli render ${PROJECT_BINARY_DIR}/worlds/example.wrl
          -o ${CMAKE_CURRENT_BINARY_DIR}/auto.png --size 32x32)
set_tests_properties(Render.AutoSaysItChoseCpuraycastOnLlvmpipe PROPERTIES
  PASS_REGULAR_EXPRESSION "method auto: cpuraycast \\(GL_RENDERER is llvmpipe[^\n]*a software rasteriser\\)"
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")

# `volscene view` says what it needs when it was built without GLFW or imgui.
if(NOT TARGET volscene_viewer)
  add_test(NAME View.SaysItWasBuiltWithoutTheViewer COMMAND volscene_cli view world.wrl)
  set_tests_properties(View.SaysItWasBuiltWithoutTheViewer PROPERTIES
    PASS_REGULAR_EXPRESSION "built without the viewer")
endif()

# The command line (tools/): help, version, refusals before any work, image formats.
# add_cli_test(NAME EXIT N [OUTPUT REGEX] [WRITES FILE [MAGIC HEX]] [WRITES_NOTHING FILE]
#              ARGS ...) runs `volscene ARGS` through cli_run.cmake, which says what each means.
function(add_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 cli "" "EXIT;OUTPUT;WRITES;MAGIC;WRITES_NOTHING" "ARGS")
  set(defines -DEXIT=${cli_EXIT})
  foreach(key OUTPUT WRITES MAGIC WRITES_NOTHING)
    if(DEFINED cli_${key})
      list(APPEND defines "-D${key}=${cli_${key}}")
    endif()
  endforeach()
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} ${defines} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_run.cmake
            -- $<TARGET_FILE:volscene_cli> ${cli_ARGS})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endfunction()

set(cli_world ${PROJECT_BINARY_DIR}/worlds/example.wrl)
set(cli_out ${CMAKE_CURRENT_BINARY_DIR}/cli)
file(MAKE_DIRECTORY ${cli_out})
# A small reference render: fast, and the method with a depth output.
set(cli_small --method reference --size 8x6)

add_cli_test(Cli.HelpAtTheTop EXIT 0 ARGS --help
  OUTPUT "Usage: volscene .*Subcommands:.*check.*render.*view.*bench.*generate.*world.*convert")
add_cli_test(Cli.ShortHelpAtTheTop EXIT 0 ARGS -h OUTPUT "Subcommands:")
foreach(command check render view bench generate world convert)
  add_cli_test(Cli.HelpOn.${command} EXIT 0 ARGS ${command} --help
    OUTPUT "Usage: volscene ${command} .*--help")
  add_cli_test(Cli.ShortHelpOn.${command} EXIT 0 ARGS ${command} -h
    OUTPUT "Usage: volscene ${command} ")
endforeach()
add_cli_test(Cli.PrintsTheVersion EXIT 0 ARGS --version OUTPUT "^volscene ${PROJECT_VERSION}\n$")
add_cli_test(Cli.WantsASubcommand EXIT 2 OUTPUT "subcommand is required")
add_cli_test(Cli.RefusesAnUnknownSubcommand EXIT 2 ARGS frobnicate
  OUTPUT "\"frobnicate\" is not a subcommand \\(check, render, view, bench, generate, world, convert\\)")
add_cli_test(Cli.CheckWantsAWorld EXIT 2 ARGS check OUTPUT "WORLD is required")
# A volume file opened directly: written out as its world ("#VRML"), and rendered framed.
set(cli_volume ${PROJECT_BINARY_DIR}/worlds/data/engine-block.nrrd)
add_cli_test(Cli.WorldWritesTheWorldOfAVolume EXIT 0 WRITES ${cli_out}/engine.wrl MAGIC 2356524d4c
  ARGS world ${cli_volume} -o ${cli_out}/engine.wrl)
add_cli_test(Cli.WorldWantsAnOutput EXIT 2 ARGS world ${cli_volume} OUTPUT "--output is required")
add_cli_test(Cli.RendersAVolumeFileDirectly EXIT 0 WRITES ${cli_out}/volume.png MAGIC 89504e47
  ARGS render ${cli_volume} -o ${cli_out}/volume.png ${cli_small} --view-all)
add_cli_test(Cli.ChecksAVolumeFileAsItsWorld EXIT 0 ARGS check ${cli_volume}
  OUTPUT "volume engine-block.nrrd: NRRD 128x128x128 uint8")
add_cli_test(Cli.ViewWantsAWorld EXIT 2 ARGS view OUTPUT "WORLD is required")
add_cli_test(Cli.RenderWantsAnOutput EXIT 2 ARGS render ${cli_world} OUTPUT "--output is required")

add_cli_test(Cli.RefusesAnUnknownOption EXIT 2 WRITES_NOTHING ${cli_out}/unknown.png
  ARGS render ${cli_world} -o ${cli_out}/unknown.png --colour red OUTPUT "--colour")
add_cli_test(Cli.RefusesDepthFromAMethodWithoutDepth EXIT 2
  WRITES_NOTHING ${cli_out}/gl-depth.png
  ARGS render ${cli_world} -o ${cli_out}/gl-depth.png --method raycast --depth ${cli_out}/d.exr
  OUTPUT "volscene render: --depth: raycast writes no depth image \\(reference, shearwarp, cpuraycast, auto do\\)")
add_cli_test(Cli.RefusesOrbitWithoutFrames EXIT 2 WRITES_NOTHING ${cli_out}/orbit.png
  ARGS render ${cli_world} -o ${cli_out}/orbit.png --orbit 10 OUTPUT "--orbit requires --frames")
add_cli_test(Cli.RefusesPreintegratedWithoutPreIntegration EXIT 2
  WRITES_NOTHING ${cli_out}/pre.png
  ARGS render ${cli_world} -o ${cli_out}/pre.png ${cli_small} --preintegrated
  OUTPUT "--preintegrated: reference has no pre-integration \\(raycast, slices3d, slices2d, auto have\\)")
add_cli_test(Cli.RefusesAnOutputThatIsADirectory EXIT 2
  ARGS render ${cli_world} -o ${cli_out} ${cli_small} OUTPUT "cli: is a directory")
add_cli_test(Cli.RefusesAnExtensionNoFormatWrites EXIT 2 WRITES_NOTHING ${cli_out}/image.nope
  ARGS render ${cli_world} -o ${cli_out}/image.nope ${cli_small}
  OUTPUT "image.nope: no image format is written with \".nope\"")
add_cli_test(Cli.RefusesDepthInAnEightBitFormat EXIT 2 WRITES_NOTHING ${cli_out}/depth8.png
  ARGS render ${cli_world} -o ${cli_out}/depth8.png ${cli_small} --depth ${cli_out}/depth.png
  OUTPUT "--depth .*depth.png: depth images need a float format")
add_cli_test(Cli.RefusesABadSize EXIT 2 WRITES_NOTHING ${cli_out}/size.png
  ARGS render ${cli_world} -o ${cli_out}/size.png --size 0x6 OUTPUT "--size: wants WxH")
add_cli_test(Cli.RefusesAnUnknownMethod EXIT 2 WRITES_NOTHING ${cli_out}/method.png
  ARGS render ${cli_world} -o ${cli_out}/method.png --method fast
  OUTPUT "\"fast\" is not one of: reference raycast slices3d slices2d shearwarp cpuraycast")
add_cli_test(Cli.RefusesAFrameCountOfZero EXIT 2 WRITES_NOTHING ${cli_out}/frames.png
  ARGS render ${cli_world} -o ${cli_out}/frames.png --frames 0 OUTPUT "--frames")
add_cli_test(Cli.ViewRefusesAMethodWithoutAWindow EXIT 2
  ARGS view ${cli_world} --method shearwarp OUTPUT "not one of: raycast slices3d slices2d")
add_cli_test(Cli.ViewRefusesAfterWithoutScreenshot EXIT 2
  ARGS view ${cli_world} --after 3 OUTPUT "--after requires --screenshot")
add_cli_test(Cli.GenerateRefusesAnUnknownKind EXIT 2
  ARGS generate teapot ${cli_out}/teapot.nrrd WRITES_NOTHING ${cli_out}/teapot.nrrd
  OUTPUT "\"teapot\" is not one of: .*engine-block")
add_cli_test(Cli.GenerateRefusesBadDims EXIT 2
  ARGS generate blobs ${cli_out}/blobs.nrrd --dims 4x4 WRITES_NOTHING ${cli_out}/blobs.nrrd
  OUTPUT "--dims: wants N or XxYxZ")
add_cli_test(Cli.GenerateTakesOptionsFirst EXIT 0
  ARGS generate --dims=4x5x6 --gzip blobs ${cli_out}/blobs-first.nrrd
  WRITES ${cli_out}/blobs-first.nrrd MAGIC 4e52524430)
# `volscene convert` writes the encoding OUT's extension names, gzipped for z / .gz.
add_cli_test(Cli.ConvertWritesXml EXIT 0 WRITES ${cli_out}/example.x3d MAGIC 3c3f786d6c
  ARGS convert ${cli_world} ${cli_out}/example.x3d)
add_cli_test(Cli.ConvertWritesGzippedXml EXIT 0 WRITES ${cli_out}/example.x3dz MAGIC 1f8b
  ARGS convert ${cli_world} ${cli_out}/example.x3dz)
add_cli_test(Cli.ConvertWritesX3dClassic EXIT 0 WRITES ${cli_out}/example.x3dv MAGIC 23583344
  ARGS convert ${cli_world} ${cli_out}/example.x3dv)
add_cli_test(Cli.ConvertRefusesAnUnknownExtension EXIT 2 WRITES_NOTHING ${cli_out}/example.obj
  ARGS convert ${cli_world} ${cli_out}/example.obj OUTPUT "wants .x3d, .x3dv or .wrl")
add_cli_test(Cli.ConvertWantsTwoFiles EXIT 2 ARGS convert ${cli_world} OUTPUT "OUT is required")
add_cli_test(Cli.BenchWantsSomethingToMeasure EXIT 2
  ARGS bench --out ${cli_out}/bench --no-scaling OUTPUT "nothing to measure")

add_cli_test(Cli.RefusesAnUnknownViewpoint EXIT 1 WRITES_NOTHING ${cli_out}/top.png
  ARGS render ${PROJECT_BINARY_DIR}/worlds/drag-clip.wrl -o ${cli_out}/top.png ${cli_small}
       --viewpoint Top
  OUTPUT "drag-clip.wrl has no Viewpoint \"Top\"\; its viewpoints are: 0 Front \"front\", 1 Side \"side\"")
add_cli_test(Cli.RendersAViewpointByIndex EXIT 0 WRITES ${cli_out}/side.png
  ARGS render ${PROJECT_BINARY_DIR}/worlds/drag-clip.wrl -o ${cli_out}/side.png ${cli_small}
       --viewpoint 1)
add_cli_test(Cli.TakesOptionEqualsValue EXIT 0 WRITES ${cli_out}/equals.png MAGIC 89504e47
  ARGS render --output=${cli_out}/equals.png --method=reference --size=8x6 ${cli_world})
add_cli_test(Cli.TakesOptionsBeforeTheWorld EXIT 0 WRITES ${cli_out}/before.png
  ARGS render ${cli_small} -o ${cli_out}/before.png ${cli_world})
# A renderer's message, which has no location of its own, names the world.
add_cli_test(Cli.MessagesNameTheWorld EXIT 0 WRITES ${cli_out}/styles.png
  ARGS render ${PROJECT_BINARY_DIR}/worlds/x3d-styles.x3dv -o ${cli_out}/styles.png
       --method shearwarp --size 8x6
  OUTPUT "worlds/x3d-styles.x3dv: warning: shearwarp does not draw")
# Each format by its magic number; image_test.cpp reads them back value by value.
foreach(format "png;89504e47" "jpg;ffd8ff" "exr;762f3101" "tif;49492a00")
  list(GET format 0 extension)
  list(GET format 1 magic)
  add_cli_test(Cli.WritesImageFormat.${extension} EXIT 0 WRITES ${cli_out}/image.${extension}
    MAGIC ${magic} ARGS render ${cli_world} -o ${cli_out}/image.${extension} ${cli_small})
endforeach()
add_cli_test(Cli.WritesDepthAsEXR EXIT 0 WRITES ${cli_out}/depth.exr MAGIC 762f3101
  ARGS render ${cli_world} -o ${cli_out}/with-depth.png ${cli_small} --depth ${cli_out}/depth.exr)
