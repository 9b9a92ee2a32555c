# The five motor/propeller/ESC sets of thesis §2.3.3 and App. B.3, in the order of Table 2.3.
# Static thrust-stand data from the RCbenchmark database as printed in App. B.3 (RPM, kgf,
# N = kgf x 9.8 as printed, N m). The efficiencies at hover are the thesis's (its data tables
# carry no power columns); printed_hover_rpm is App. B.3's value, checked against the fit (E4).
- id: 1
  name: Carbon Fiber 5030
  file: carbon-5030.csv
  propeller: Carbon Fiber 5030
  motor: TBS Ethix Mr Steele 2306 2345Kv Silk V2
  esc: EMAX BLHeli 80A UBEC 5A 5V
  motor_efficiency_pct: 62
  total_efficiency_pct: 59
  printed_hover_rpm: 25953
- id: 2
  name: Gemfan 5040R
  file: gemfan-5040r.csv
  propeller: Gemfan 5040 R
  motor: Hypetrain Blaster 2207 2450Kv
  esc: EMAX BLHeli 30A BEC 2A 5V
  motor_efficiency_pct: 72
  total_efficiency_pct: 76
  printed_hover_rpm: 19332
- id: 3
  name: HQ Prop 5045
  file: hq-5045.csv
  propeller: HQ Prop 5045
  motor: DYS Samguk Shu 2306 2500Kv
  esc: Flycolor XCross BLHeli32 50A
  motor_efficiency_pct: 71
  total_efficiency_pct: 77
  printed_hover_rpm: 13639
- id: 4
  name: HQ Prop 5050
  file: hq-5050.csv
  propeller: HQ Prop 5050
  motor: DYS Samguk Shu 2306 2500Kv
  esc: Flycolor XCross BLHeli32 50A
  motor_efficiency_pct: 63
  total_efficiency_pct: 75
  printed_hover_rpm: 13933
- id: 5
  name: Gemfan 5050BN
  file: gemfan-5050bn.csv
  propeller: Gemfan 5050 3-Blades BN
  motor: Hypetrain Blaster 2207 2450Kv
  esc: EMAX BLHeli 80A UBEC 5A 5V
  motor_efficiency_pct: 62
  total_efficiency_pct: 68
  printed_hover_rpm: 19085
