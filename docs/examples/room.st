# The playroom's camera: one sensor, one reading per line (ms)
(Sensor Room)
(SensorValue Playing 0)
(SensorValue Napping 10000)   ; the child lies down
