dpig:
  max_interactions: 200000
