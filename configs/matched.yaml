# Thesis values with the filters matched to the sensor noise and the attitude weights
# as App. G.6.2 applies them (docs/errata.md, E22, E23, E26).
preset: matched
