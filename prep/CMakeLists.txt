# prep: data preparation, from captures to training motions: retargeting onto the synthesis arm,
# segmentation into tasks, and the generator of the bundled synthetic reaching set.
synergy_library(prep
  SOURCES
    retarget.cpp
    segmentation.cpp
    synthetic_reaching.cpp
  PUBLIC_LIBS core io)
