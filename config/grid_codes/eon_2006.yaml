# Germany, E.ON Netz GmbH, "Grid Code - High and extra high voltage" (1 April 2006), section
# 3.3.13.5, Figure 6: the voltage at the grid connection point against time for a type 2
# generating plant (not a synchronous generator directly connected: wind turbines). Above limit
# line 1 the plant must not disconnect: 0 pu for 150 ms, 0.7 pu from 150 ms to 700 ms, then a
# straight line to 0.9 pu at 1.5 s. Below it disconnection is allowed. Points as drawn in that
# figure (limit line 1 only); check against the code in force (the German VDE-AR-N 4120 today).
grid_code:
  name: eon_2006
  source: "E.ON Netz Grid Code, High and extra high voltage (2006), section 3.3.13.5, Figure 6, limit line 1"
  low_time_s: [0.0, 0.15, 0.15, 0.7, 1.5]
  low_v_pu: [0.0, 0.0, 0.7, 0.7, 0.9]
