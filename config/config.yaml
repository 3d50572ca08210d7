# Scenes to run (shipped names, or keys of scene_files for your own YAML files).
scenes:
  - default
# Your own scene files: name -> path (relative to the working directory).
scene_files: {}
# Run only this many steps of each scene (null: the scene's whole duration).
steps: null
