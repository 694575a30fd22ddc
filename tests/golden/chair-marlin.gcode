; wireart program: wire 1 of 1
; profile marlin: 1.00 mm spring steel
; cut length 420.8 mm, developed 385.8 mm
; 5 bends in 6 steps, die radius 3.00 mm
; load the wire with 25.0 mm in the grip
M302 P1
M211 S0
G21
G90
M83
; bend 1 of 5: feed 35.631 roll 0.000 bend 90.000 cmd 97.000
G1 E35.631 F1800
G1 Y97.000 F3000
G1 Y0.000 F3000
; bend 2 of 5: feed 79.714 roll -56.310 bend -90.000 cmd -97.000
G1 E79.714 F1800
G1 X-56.310 F6000
G1 Y-97.000 F3000
G1 Y0.000 F3000
; bend 3 of 5: feed 58.286 roll -90.000 bend 90.000 cmd 97.000
G1 E58.286 F1800
G1 X-146.310 F6000
G1 Y97.000 F3000
G1 Y0.000 F3000
; bend 4 of 5: feed 47.571 roll 90.000 bend 90.000 cmd 97.000
G1 E47.571 F1800
G1 X-56.310 F6000
G1 Y97.000 F3000
G1 Y0.000 F3000
; BY HAND: bend 5 swings the formed wire 85.0 mm into the machine
; hold the formed wire clear while it bends, then resume
M0
; bend 5 of 5: feed 58.286 roll -90.000 bend 90.000 cmd 97.000
G1 E58.286 F1800
G1 X-146.310 F6000
G1 Y97.000 F3000
G1 Y0.000 F3000
; step 6 of 6: feed 82.714 roll 0.000
G1 E82.714 F1800
; park
G1 X0.000 F6000
M400
; cut the wire at the die, leave 10.0 mm tail, then resume
M0
