# Helpers shared by the rules. The epd command of the environment that runs snakemake.
import os
import sys

EPD = os.path.join(os.path.dirname(sys.executable), "epd")


def scene_arg(scene):
    """A shipped scene name, or the path of a scene file listed in config['scene_files']."""
    return config.get("scene_files", {}).get(scene, scene)
