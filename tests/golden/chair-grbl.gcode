(wireart program: wire 1 of 1)
(profile grbl: 1.00 mm stainless steel 302)
(cut length 426.2 mm, developed 386.2 mm)
(5 bends in 6 steps, die radius 2.80 mm)
(load the wire with 30.0 mm in the grip)
G21
G91
G94
(bend 1 of 5: feed 35.831 roll 0.000 bend 90.000 cmd 97.400)
G1 X35.831 F2000
G1 Z97.400 F3600
G1 Z-97.400 F3600
(bend 2 of 5: feed 80.114 roll -56.310 bend -90.000 cmd -97.400)
G1 X80.114 F2000
G1 Y-56.310 F7200
G1 Z-97.400 F3600
G1 Z97.400 F3600
(bend 3 of 5: feed 58.686 roll -90.000 bend 90.000 cmd 97.400)
G1 X58.686 F2000
G1 Y-90.000 F7200
G1 Z97.400 F3600
G1 Z-97.400 F3600
(bend 4 of 5: feed 47.971 roll 90.000 bend 90.000 cmd 97.400)
G1 X47.971 F2000
G1 Y90.000 F7200
G1 Z97.400 F3600
G1 Z-97.400 F3600
(BY HAND: bend 5 swings the formed wire 86.2 mm into the machine)
(hold the formed wire clear while it bends, then resume)
M0
(bend 5 of 5: feed 58.686 roll -90.000 bend 90.000 cmd 97.400)
G1 X58.686 F2000
G1 Y-90.000 F7200
G1 Z97.400 F3600
G1 Z-97.400 F3600
(step 6 of 6: feed 82.914 roll 0.000)
G1 X82.914 F2000
(park)
G1 Y146.310 F7200
(cut the wire at the die, leave 10.0 mm tail, then resume)
M0
M2
