// Generated once from a Python description and kept as JSON text; edit the
// JSON directly. Each must parse with ScenarioFromJson (presets_test.cc).
#include "engine/sim/presets.h"

#include <map>

#include "engine/core/error.h"

namespace skywatch::sim {
namespace {

struct Preset {
  const char* name;
  const char* json;
};

const Preset kPresets[] = {
    {"demo", R"json({
  "name": "demo",
  "description": "The built-in demo site of skywatch serve: four fisheye cameras looking up, three UAVs of the 350/650/1133 mm classes, a bird, light clouds.",
  "duration_s": 30,
  "frame_rate": 15,
  "sensor": {
    "noise_sigma": 2.0,
    "exposure_s": 0.004,
    "channels": 1
  },
  "rig": {
    "cameras": [
      {
        "id": "cam1",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            0,
            0
          ],
          "tilt_deg": 0,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam2",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            15,
            2,
            0.5
          ],
          "tilt_deg": 8,
          "tilt_azimuth_deg": 90,
          "roll_deg": 0
        }
      },
      {
        "id": "cam3",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            2,
            15,
            0
          ],
          "tilt_deg": 8,
          "tilt_azimuth_deg": 0,
          "roll_deg": 30
        }
      },
      {
        "id": "cam4",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            17,
            16,
            1
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 45,
          "roll_deg": -20
        }
      }
    ]
  },
  "uavs": [
    {
      "id": "uav1",
      "wheelbase_mm": 650,
      "colour": [
        35,
        35,
        40
      ],
      "path": {
        "type": "waypoints",
        "points": [
          [
            -30,
            -20,
            40
          ],
          [
            40,
            -15,
            45
          ],
          [
            45,
            35,
            50
          ],
          [
            -25,
            40,
            42
          ]
        ],
        "speed_mps": 8,
        "loop": true
      }
    },
    {
      "id": "uav2",
      "wheelbase_mm": 350,
      "colour": [
        200,
        60,
        40
      ],
      "path": {
        "type": "random",
        "center": [
          8,
          8,
          30
        ],
        "half_extent": [
          35,
          35,
          10
        ],
        "speed_mps": 6
      }
    },
    {
      "id": "uav3",
      "wheelbase_mm": 1133,
      "colour": [
        60,
        60,
        60
      ],
      "path": {
        "type": "lawnmower",
        "corner": [
          -40,
          -40
        ],
        "size": [
          90,
          90
        ],
        "spacing_m": 15,
        "altitude_m": 70,
        "speed_mps": 7
      }
    }
  ],
  "birds": [
    {
      "id": "bird1",
      "wingspan_m": 0.6,
      "path": {
        "type": "random",
        "center": [
          5,
          5,
          25
        ],
        "half_extent": [
          40,
          40,
          8
        ],
        "speed_mps": 10
      }
    }
  ],
  "weather": {
    "clouds": {
      "cover": 0.3,
      "altitude_m": 1500,
      "velocity_mps": [
        6,
        2
      ]
    },
    "sun": {
      "azimuth_deg": 150,
      "elevation_deg": 40,
      "glare": 0.4
    },
    "illumination": {
      "amplitude": 0.05,
      "period_s": 120
    }
  },
  "observations": {
    "noise_sigma_px": 0.3,
    "miss_probability": 0.02,
    "clutter_per_frame": 0.2
  }
})json"},
    {"crossing", R"json({
  "name": "crossing",
  "description": "Two UAVs whose paths cross above a three-camera array, plus clutter: a bird, a static light, random false candidates.",
  "duration_s": 4,
  "frame_rate": 20,
  "sensor": {
    "noise_sigma": 2.0,
    "exposure_s": 0.004,
    "channels": 1
  },
  "rig": {
    "cameras": [
      {
        "id": "cam1",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            0,
            0
          ],
          "tilt_deg": 0,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam2",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            14,
            0,
            0
          ],
          "tilt_deg": 6,
          "tilt_azimuth_deg": 90,
          "roll_deg": 0
        }
      },
      {
        "id": "cam3",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            7,
            12,
            0
          ],
          "tilt_deg": 6,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      }
    ]
  },
  "uavs": [
    {
      "id": "uav1",
      "wheelbase_mm": 650,
      "colour": [
        35,
        35,
        40
      ],
      "path": {
        "type": "waypoints",
        "points": [
          [
            -20,
            2,
            35
          ],
          [
            40,
            12,
            35
          ]
        ],
        "speed_mps": 12,
        "loop": false
      }
    },
    {
      "id": "uav2",
      "wheelbase_mm": 350,
      "colour": [
        50,
        40,
        40
      ],
      "path": {
        "type": "waypoints",
        "points": [
          [
            2,
            -20,
            38
          ],
          [
            12,
            40,
            32
          ]
        ],
        "speed_mps": 12,
        "loop": false
      }
    }
  ],
  "birds": [
    {
      "id": "bird1",
      "wingspan_m": 0.5,
      "path": {
        "type": "waypoints",
        "points": [
          [
            -15,
            20,
            18
          ],
          [
            30,
            -10,
            22
          ]
        ],
        "speed_mps": 9,
        "loop": false
      }
    }
  ],
  "lights": [
    {
      "id": "mast",
      "position": [
        30,
        30,
        12
      ],
      "intensity": 220,
      "radius_m": 0.3
    }
  ],
  "weather": {
    "clouds": {
      "cover": 0.2,
      "altitude_m": 1200
    }
  },
  "observations": {
    "noise_sigma_px": 0.3,
    "miss_probability": 0.03,
    "clutter_per_frame": 0.5,
    "false_targets": [
      {
        "camera": "cam2",
        "position_px": [
          700,
          300
        ],
        "jitter_px": 0.4,
        "probability": 0.8
      }
    ]
  }
})json"},
    {"swarm", R"json({
  "name": "swarm",
  "description": "Five UAVs manoeuvring close together above four cameras.",
  "duration_s": 10,
  "frame_rate": 15,
  "sensor": {
    "noise_sigma": 2.0,
    "channels": 1
  },
  "rig": {
    "cameras": [
      {
        "id": "cam1",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            0,
            0
          ],
          "tilt_deg": 0,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam2",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            20,
            0,
            0
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 90,
          "roll_deg": 0
        }
      },
      {
        "id": "cam3",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            20,
            0
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam4",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            20,
            20,
            0
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 45,
          "roll_deg": 0
        }
      }
    ]
  },
  "uavs": [
    {
      "id": "uav1",
      "wheelbase_mm": 350,
      "colour": [
        35,
        35,
        40
      ],
      "path": {
        "type": "random",
        "center": [
          22.0,
          10.0,
          35
        ],
        "half_extent": [
          18,
          18,
          5
        ],
        "speed_mps": 5
      }
    },
    {
      "id": "uav2",
      "wheelbase_mm": 650,
      "colour": [
        200,
        200,
        205
      ],
      "path": {
        "type": "random",
        "center": [
          13.71,
          21.41,
          39
        ],
        "half_extent": [
          18,
          18,
          5
        ],
        "speed_mps": 6
      }
    },
    {
      "id": "uav3",
      "wheelbase_mm": 350,
      "colour": [
        60,
        50,
        45
      ],
      "path": {
        "type": "random",
        "center": [
          0.29,
          17.05,
          43
        ],
        "half_extent": [
          18,
          18,
          5
        ],
        "speed_mps": 7
      }
    },
    {
      "id": "uav4",
      "wheelbase_mm": 1133,
      "colour": [
        180,
        40,
        40
      ],
      "path": {
        "type": "random",
        "center": [
          0.29,
          2.95,
          47
        ],
        "half_extent": [
          18,
          18,
          5
        ],
        "speed_mps": 8
      }
    },
    {
      "id": "uav5",
      "wheelbase_mm": 650,
      "colour": [
        30,
        30,
        30
      ],
      "path": {
        "type": "random",
        "center": [
          13.71,
          -1.41,
          51
        ],
        "half_extent": [
          18,
          18,
          5
        ],
        "speed_mps": 9
      }
    }
  ],
  "weather": {
    "clouds": {
      "cover": 0.25
    }
  },
  "observations": {
    "noise_sigma_px": 0.3,
    "miss_probability": 0.03,
    "clutter_per_frame": 0.3
  }
})json"},
    {"calibration-flight", R"json({
  "name": "calibration-flight",
  "description": "Night calibration flight: a UAV carrying a near-infrared lamp flies a lawn-mower pattern through the fields of view of four cameras; dark sky, two interfering lights.",
  "duration_s": 40,
  "frame_rate": 10,
  "mode": "nir",
  "sensor": {
    "noise_sigma": 1.5,
    "exposure_s": 0.002,
    "channels": 1,
    "vignetting": 0.1,
    "black_level": 3
  },
  "rig": {
    "cameras": [
      {
        "id": "cam1",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            0,
            0
          ],
          "tilt_deg": 0,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam2",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            12,
            0,
            0
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 90,
          "roll_deg": 0
        }
      },
      {
        "id": "cam3",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            12,
            0
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam4",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            12,
            12,
            0
          ],
          "tilt_deg": 5,
          "tilt_azimuth_deg": 45,
          "roll_deg": 0
        }
      }
    ]
  },
  "uavs": [
    {
      "id": "lamp",
      "wheelbase_mm": 650,
      "path": {
        "type": "lawnmower",
        "corner": [
          -24,
          -24
        ],
        "size": [
          60,
          60
        ],
        "spacing_m": 12,
        "altitude_m": 25,
        "speed_mps": 6,
        "loop": true
      },
      "lamp": {
        "peak": 600,
        "beam_half_angle_deg": 60,
        "spot_radius_m": 0.25,
        "min_spot_radius_px": 3,
        "profile": "cone"
      }
    }
  ],
  "lights": [
    {
      "id": "street1",
      "position": [
        40,
        -30,
        6
      ],
      "intensity": 160,
      "radius_m": 0.4
    },
    {
      "id": "beacon",
      "position": [
        -35,
        30,
        20
      ],
      "intensity": 200,
      "radius_m": 0.2,
      "blink_hz": 1
    }
  ],
  "weather": {
    "sky": {
      "zenith": [
        6,
        6,
        8
      ],
      "horizon": [
        14,
        14,
        16
      ]
    }
  },
  "observations": {
    "noise_sigma_px": 0.15,
    "miss_probability": 0.01,
    "clutter_per_frame": 0.05
  }
})json"},
    {"weather", R"json({
  "name": "weather",
  "description": "Bad weather in colour: rain streaks, heavy moving clouds, sun glare, slow illumination change, a bird, two UAVs.",
  "duration_s": 6,
  "frame_rate": 15,
  "sensor": {
    "noise_sigma": 3.0,
    "channels": 3
  },
  "rig": {
    "cameras": [
      {
        "id": "cam1",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            0,
            0,
            0
          ],
          "tilt_deg": 0,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      },
      {
        "id": "cam2",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            12,
            0,
            0
          ],
          "tilt_deg": 6,
          "tilt_azimuth_deg": 90,
          "roll_deg": 0
        }
      },
      {
        "id": "cam3",
        "model": "kannala_brandt",
        "width": 1024,
        "height": 1024,
        "fov_deg": 160,
        "intrinsics": {
          "fx": 359.36,
          "fy": 359.72,
          "cx": 512.8,
          "cy": 510.6,
          "k": [
            0.018,
            -0.004,
            0.0008,
            0.0
          ]
        },
        "mount": {
          "position": [
            6,
            10,
            0
          ],
          "tilt_deg": 6,
          "tilt_azimuth_deg": 0,
          "roll_deg": 0
        }
      }
    ]
  },
  "uavs": [
    {
      "id": "uav1",
      "wheelbase_mm": 650,
      "colour": [
        40,
        40,
        45
      ],
      "path": {
        "type": "waypoints",
        "points": [
          [
            -25,
            0,
            30
          ],
          [
            35,
            10,
            40
          ],
          [
            10,
            35,
            35
          ]
        ],
        "speed_mps": 8,
        "loop": true
      }
    },
    {
      "id": "uav2",
      "wheelbase_mm": 350,
      "path": {
        "type": "hover",
        "position": [
          8,
          6,
          22
        ],
        "drift_m": 0.5
      }
    }
  ],
  "birds": [
    {
      "id": "bird1",
      "wingspan_m": 0.7,
      "flap_hz": 3,
      "path": {
        "type": "random",
        "center": [
          5,
          5,
          20
        ],
        "half_extent": [
          30,
          30,
          6
        ],
        "speed_mps": 11
      }
    }
  ],
  "weather": {
    "sky": {
      "zenith": [
        150,
        160,
        175
      ],
      "horizon": [
        190,
        195,
        200
      ]
    },
    "clouds": {
      "cover": 0.6,
      "altitude_m": 800,
      "velocity_mps": [
        10,
        4
      ],
      "opacity": 0.9,
      "colour": [
        215,
        215,
        220
      ]
    },
    "sun": {
      "azimuth_deg": 200,
      "elevation_deg": 55,
      "glare": 0.6
    },
    "illumination": {
      "amplitude": 0.15,
      "period_s": 20
    },
    "precipitation": {
      "kind": "rain",
      "drops_per_frame": 40
    }
  },
  "observations": {
    "noise_sigma_px": 0.5,
    "miss_probability": 0.08,
    "clutter_per_frame": 1.5
  }
})json"},
};

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const Preset& p : kPresets) names.push_back(p.name);
  return names;
}

const std::string& PresetJson(const std::string& name) {
  static const auto* texts = [] {
    auto* m = new std::map<std::string, std::string>;
    for (const Preset& p : kPresets) (*m)[p.name] = std::string(p.json) + "\n";
    return m;
  }();
  const auto it = texts->find(name);
  if (it == texts->end()) {
    std::string known;
    for (const Preset& p : kPresets) known += (known.empty() ? "" : ", ") + std::string(p.name);
    throw InputError("unknown preset '" + name + "' (known: " + known + ")");
  }
  return it->second;
}

std::string PresetDescription(const std::string& name) { return PresetScenario(name).description; }

Scenario PresetScenario(const std::string& name) {
  return ScenarioFromJson(PresetJson(name), "preset " + name);
}

}  // namespace skywatch::sim
