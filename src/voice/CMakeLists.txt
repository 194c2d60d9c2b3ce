# semcage_voice: offline voice commands (issue 4). Optional: without PocketSphinx or PortAudio
# it is skipped with a message and everything else builds as before. Nothing in the core links
# it; front ends that want voice link it.
#
# Debian's pocketsphinx.pc lists ${includedir}/sphinxbase, which does not exist (sphinxbase's
# headers live under the multiarch include dir), so pkg_check_modules(... IMPORTED_TARGET)
# fails; the headers and libraries are found here one by one instead.

find_package(PkgConfig QUIET)
set(_semcage_ps_hints "")
set(_semcage_ps_modeldir "")
if(PKG_CONFIG_FOUND)
  pkg_check_modules(SEMCAGE_PC_POCKETSPHINX QUIET pocketsphinx)
  pkg_check_modules(SEMCAGE_PC_PORTAUDIO QUIET portaudio-2.0)
  if(SEMCAGE_PC_POCKETSPHINX_FOUND)
    pkg_get_variable(_semcage_ps_modeldir pocketsphinx modeldir)
    set(_semcage_ps_hints ${SEMCAGE_PC_POCKETSPHINX_INCLUDE_DIRS})
  endif()
endif()

find_path(SEMCAGE_POCKETSPHINX_INCLUDE_DIR pocketsphinx.h
  HINTS ${_semcage_ps_hints} PATH_SUFFIXES pocketsphinx)
# pocketsphinx.h includes sphinxbase headers without their directory (<cmd_ln.h>), so both the
# directory above sphinxbase/ and sphinxbase/ itself are needed.
find_path(SEMCAGE_SPHINXBASE_INCLUDE_DIR sphinxbase/fsg_model.h
  HINTS ${_semcage_ps_hints} PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE})
find_library(SEMCAGE_POCKETSPHINX_LIBRARY pocketsphinx)
find_library(SEMCAGE_SPHINXBASE_LIBRARY sphinxbase)
find_path(SEMCAGE_PORTAUDIO_INCLUDE_DIR portaudio.h HINTS ${SEMCAGE_PC_PORTAUDIO_INCLUDE_DIRS})
find_library(SEMCAGE_PORTAUDIO_LIBRARY portaudio HINTS ${SEMCAGE_PC_PORTAUDIO_LIBRARY_DIRS})
find_library(SEMCAGE_ASOUND_LIBRARY asound)  # optional: only to quieten ALSA's probing messages

set(_semcage_voice_missing "")
foreach(_v SEMCAGE_POCKETSPHINX_INCLUDE_DIR SEMCAGE_SPHINXBASE_INCLUDE_DIR SEMCAGE_POCKETSPHINX_LIBRARY
           SEMCAGE_SPHINXBASE_LIBRARY SEMCAGE_PORTAUDIO_INCLUDE_DIR SEMCAGE_PORTAUDIO_LIBRARY)
  if(NOT ${_v})
    list(APPEND _semcage_voice_missing ${_v})
  endif()
endforeach()
if(_semcage_voice_missing)
  message(STATUS "semcage_voice (voice commands) skipped: not found: ${_semcage_voice_missing}. "
                 "Install libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us portaudio19-dev to build it.")
  return()
endif()
if(NOT _semcage_ps_modeldir)
  set(_semcage_ps_modeldir /usr/share/pocketsphinx/model)
endif()
message(STATUS "semcage_voice: PocketSphinx ${SEMCAGE_POCKETSPHINX_LIBRARY}, model dir ${_semcage_ps_modeldir}, "
               "PortAudio ${SEMCAGE_PORTAUDIO_LIBRARY}")

add_library(semcage::pocketsphinx INTERFACE IMPORTED)
target_include_directories(semcage::pocketsphinx INTERFACE
  ${SEMCAGE_POCKETSPHINX_INCLUDE_DIR} ${SEMCAGE_SPHINXBASE_INCLUDE_DIR}
  ${SEMCAGE_SPHINXBASE_INCLUDE_DIR}/sphinxbase)
target_link_libraries(semcage::pocketsphinx INTERFACE ${SEMCAGE_POCKETSPHINX_LIBRARY} ${SEMCAGE_SPHINXBASE_LIBRARY})

add_library(semcage_voice
  wav.cpp
  denoise.cpp
  vad.cpp
  grammar.cpp
  earcon.cpp
  acknowledgement.cpp
  recognizer.cpp
  adaptation.cpp
  voice_input.cpp
  audio_device.cpp
  audio_source.cpp
  live_enrolment.cpp
)
target_include_directories(semcage_voice PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(semcage_voice PRIVATE ${SEMCAGE_PORTAUDIO_INCLUDE_DIR})
target_link_libraries(semcage_voice PUBLIC semcage_core Threads::Threads ${CMAKE_DL_LIBS}
                      PRIVATE semcage::pocketsphinx ${SEMCAGE_PORTAUDIO_LIBRARY})
if(SEMCAGE_ASOUND_LIBRARY)
  target_link_libraries(semcage_voice PRIVATE ${SEMCAGE_ASOUND_LIBRARY})
endif()
target_compile_definitions(semcage_voice PRIVATE SEMCAGE_POCKETSPHINX_MODELDIR="${_semcage_ps_modeldir}")

add_subdirectory(${PROJECT_SOURCE_DIR}/apps/voice ${PROJECT_BINARY_DIR}/apps/voice)
if(SEMCAGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/voice ${PROJECT_BINARY_DIR}/tests/voice)
endif()
