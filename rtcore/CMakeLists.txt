# rtcore
