; wireart program: wire 1 of 1
; profile planar: 1.50 mm aluminium 1100
; cut length 215.9 mm, developed 187.9 mm
; 4 bends in 5 steps, die radius 4.00 mm
; load the wire with 20.0 mm in the grip
G21
G90
G92 X0 Z0
; bend 1 of 4: feed 43.00 roll 0.00 bend 53.13 cmd 55.72
G1 X43.00 F1500
G1 Z55.72 F3000
G1 Z0.00 F3000
; bend 2 of 4: feed 30.17 roll 0.00 bend -106.26 cmd -110.45
G1 X73.17 F1500
G1 Z-110.45 F3000
G1 Z0.00 F3000
; bend 3 of 4: feed 26.83 roll 0.00 bend 106.26 cmd 110.45
G1 X100.00 F1500
G1 Z110.45 F3000
G1 Z0.00 F3000
; bend 4 of 4: feed 30.17 roll 0.00 bend -53.13 cmd -55.72
G1 X130.17 F1500
G1 Z-55.72 F3000
G1 Z0.00 F3000
; step 5 of 5: feed 35.50 roll 0.00
G1 X165.67 F1500
; park
; cut the wire at the die, leave 8.0 mm tail, then resume
M0
M2
