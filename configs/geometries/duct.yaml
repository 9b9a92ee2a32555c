# A rectangular duct of 1.0 m x 0.8 m that narrows to 0.7 m x 0.6 m and steps up by 5 cm, its sections
# in a CSV beside this file. Without `motion:` it swings with the scenario's blade.
#   octospar fly normal --geometry configs/geometries/duct.yaml
name: lab-duct
shape: rectangle
sections_csv: duct-sections.csv
