uavs:
  - {position: [0, 0], sensors: [aoa]}
	- {position: [1000, 0], sensors: [aoa]}
emitters:
  - {position: [5000, 5000]}
name: "ab"
---set
name=x[31m
