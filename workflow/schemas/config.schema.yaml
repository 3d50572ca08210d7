# JSON Schema of the workflow config (config/config.yaml plus any --configfile), checked by
# snakemake.utils.validate in workflow/rules/common.smk. Scene keys themselves are checked by the
# scene schema (epd.scene; JSON copy in workflow/epd/schema/scene.schema.json) when the campaign loads.
$schema: "https://json-schema.org/draft/2020-12/schema"
description: epd workflow config
type: object
additionalProperties: false
properties:
  scenes:
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_-]{1,64}$"}
    description: single scenes to run and analyse (shipped names or keys of scene_files)
  scene_files:
    type: object
    additionalProperties: {type: string, minLength: 1}
    description: your own scene files, name -> path (relative to the working directory)
  steps:
    oneOf: [{type: "null"}, {type: integer, minimum: 1}]
    description: run only this many steps of each single scene (null = the scene's duration)
  resources:
    type: object
    additionalProperties: false
    description: job resources (Slurm turns them into sbatch options); a campaign may override `run`
    properties:
      run: {$ref: "#/$defs/job"}
      analyze: {$ref: "#/$defs/job"}
  slurm:
    type: object
    additionalProperties: false
    description: batch settings used by the slurm profile (null = the cluster's default)
    properties:
      partition: {oneOf: [{type: "null"}, {type: string, minLength: 1}]}
      account: {oneOf: [{type: "null"}, {type: string, minLength: 1}]}
  campaigns:
    type: object
    description: campaign name -> campaign
    propertyNames: {pattern: "^[A-Za-z0-9_-]{1,40}$"}
    additionalProperties: {$ref: "#/$defs/campaign"}
  report:
    $ref: "#/$defs/report"
required: [scenes, campaigns]
$defs:
  report:
    type: object
    additionalProperties: false
    required: [output, paper_numbers, sections]
    description: the reproduction report (workflow/rules/report.smk; config/report.yaml)
    properties:
      title: {type: string}
      output: {type: string, pattern: "\\.md$", description: the report page; figures and data go to <stem>/}
      command: {type: string, description: the command that regenerates the report (printed in its header)}
      paper_numbers: {type: string, minLength: 1, description: "YAML of the paper's numbers: key -> {value, line|source, quote}"}
      intro: {type: string}
      sections:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [id, kind, title]
          properties:
            id: {type: string, pattern: "^[a-z0-9_]{1,40}$"}
            kind: {enum: [fig3, phase_diagram, compare, settings, differences, cost]}
            title: {type: string}
            paper: {type: string, description: "what the paper says (prose; paper numbers as {paper:KEY})"}
            text: {type: string, description: our reading and argument (prose; no literal numbers)}
            campaign: {type: string}
            accurate: {type: string, description: the same points at the accurate preset (fig3, settings)}
            select: {type: array, minItems: 1, items: {type: string}, description: only these point labels of the campaign (compare)}
            targets: {type: object, additionalProperties: {type: string}, description: point label -> paper number key}
            order: {type: array, items: {type: string}, description: labels in increasing packing (fig3)}
            axis: {$ref: "#/$defs/scene_key"}
            reference: {type: object, required: [paper], properties: {paper: {type: string}, label: {type: string}}}
            pairs: {type: array, items: {type: array, minItems: 2, maxItems: 2, items: {type: string}}}
            boundaries:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [paper, below, above]
                properties:
                  paper: {type: string, description: key of the paper number (the axis value)}
                  label: {type: string}
                  "on": {enum: [state, t_c_class]}
                  below: {type: array, minItems: 1, items: {type: string}}
                  above: {type: array, minItems: 1, items: {type: string}}
                  reason: {type: string, description: why ours differs, when it does (prose)}
  job:
    type: object
    additionalProperties: false
    properties:
      runtime_min: {type: integer, minimum: 1, description: wall-time limit of one job (minutes)}
      mem_mb: {type: integer, minimum: 100, description: memory of one job (MB)}
  scene_key:
    type: string
    pattern: "^[a-z_0-9]+(\\.[a-z_0-9A-Z]+)*$"
  axis:
    description: the values of one axis
    oneOf:
      - {type: array, minItems: 1, items: {type: [number, string, boolean]}}
      - type: object
        additionalProperties: false
        required: [values]
        properties: {values: {type: array, minItems: 1, items: {type: [number, string, boolean]}}}
      - type: object
        additionalProperties: false
        required: [start, stop, num]
        properties:
          start: {type: number}
          stop: {type: number}
          num: {type: integer, minimum: 1, maximum: 1000}
          scale: {enum: [linear, log], default: linear}
  campaign:
    type: object
    additionalProperties: false
    required: [base_scene, seeds]
    oneOf:
      - {required: [axes], not: {required: [points]}}
      - {required: [points], not: {required: [axes]}}
    properties:
      description: {type: string}
      base_scene: {type: string, minLength: 1, description: shipped scene name or a scene YAML path}
      set:
        type: object
        description: fixed overrides, scene key (dotted) -> value
        propertyNames: {$ref: "#/$defs/scene_key"}
      axes:
        type: object
        minProperties: 1
        maxProperties: 3
        description: scene key (dotted) -> values; the first is the diagram's x axis, the second its y
        propertyNames: {$ref: "#/$defs/scene_key"}
        additionalProperties: {$ref: "#/$defs/axis"}
      points:
        type: array
        minItems: 1
        description: >-
          explicit points instead of axes: each a mapping of overrides (scene key (dotted) -> value) with an
          optional label (distinct, [A-Za-z0-9_-]); for points that differ in several keys (the Fig. 3 triplet).
          A point may run fewer replicas than the campaign (seeds: a subset of the campaign's seeds).
        items:
          type: object
          properties:
            label: {type: string, pattern: "^[A-Za-z0-9_-]{1,40}$"}
            seeds: {type: array, minItems: 1, items: {type: integer, minimum: 1, maximum: 2147483647}}
          propertyNames:
            anyOf: [{const: label}, {const: seeds}, {$ref: "#/$defs/scene_key"}]
      seeds:
        type: array
        minItems: 1
        items: {type: integer, minimum: 1, maximum: 2147483647}
        description: replica seeds (numerics.seed of each run)
      preset:
        oneOf: [{type: "null"}, {enum: [fast, balanced, accurate]}]
        default: null
        description: numerics preset written into every point scene as numerics.preset (null = none)
      steps:
        oneOf: [{type: "null"}, {type: integer, minimum: 1}]
        default: null
        description: run only this many steps (tests); null = each scene's duration
      tasks: {type: integer, minimum: 1, default: 1, description: MPI tasks of every run}
      mpi_tasks: {type: integer, minimum: 2, default: 2, description: MPI tasks of the runs in mpi_points}
      mpi_points:
        type: array
        items: {type: object, minProperties: 1}
        description: points (axis key -> value) that run on mpi_tasks tasks
      resources:
        type: object
        additionalProperties: false
        properties: {run: {$ref: "#/$defs/job"}}
      refine:
        type: object
        additionalProperties: false
        required: [levels]
        description: >-
          adaptive boundary refinement (epd.campaign.refine): bisect, level by level, neighbours along the refined
          axes whose majority class differs; points are those of the full grid with (num - 1) 2^levels + 1 values
        properties:
          axes: {type: array, minItems: 1, items: {$ref: "#/$defs/scene_key"}, description: "range axes to refine (default: all)"}
          levels: {type: integer, minimum: 1, maximum: 8, description: bisections of the coarse step}
          by:
            description: "what must differ between neighbours (a list: either)"
            default: state
            oneOf:
              - {enum: [state, tc_class]}
              - {type: array, minItems: 1, uniqueItems: true, items: {enum: [state, tc_class]}}
      figure:
        type: object
        additionalProperties: false
        properties:
          title: {type: string}
          xlog: {type: boolean}
          ylog: {type: boolean}
