$schema: "https://json-schema.org/draft/2020-12/schema"
description: the workflow config (config/config.yaml and --config)
type: object
additionalProperties: false
required: [preset]
properties:
  preset: {enum: [smoke, laptop, six_tasks, study, paper, dac], description: "a file of config/presets/"}
