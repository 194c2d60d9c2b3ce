# semcage_gestures: the hand-gesture recogniser of the paper's §4.4 on XR_EXT_hand_tracking
# joints (26 per hand), producing semcage::Command values; recorded hand streams (reader and
# writer) and synthetic hands for tests and benchmarks. It knows nothing of OpenXR: the VR front
# end copies XrHandJointLocationEXT into gestures::HandFrame. Eigen, semcage_core and semcage_view (GL-free) only.
add_library(semcage_gestures
  hand.cpp
  one_euro_filter.cpp
  hand_features.cpp
  gesture_recognizer.cpp
  hand_stream.cpp
  synthetic_hand.cpp
  gesture_edits.cpp
  demo_sequences.cpp
  hand_driver.cpp
  hand_replay.cpp
)
target_include_directories(semcage_gestures PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(semcage_gestures PUBLIC semcage_view semcage_core)
