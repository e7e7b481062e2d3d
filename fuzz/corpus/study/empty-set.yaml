base: ../fig7a.yaml
factors:
  - name: beta
    variants:
      - {name: base, set: {}}
      - {name: beta20, set: {planner.beta_max: 20}}
