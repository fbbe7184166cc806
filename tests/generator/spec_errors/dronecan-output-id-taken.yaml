file: dronecan.yaml
replace: "    type: landd.DisarmRequest\n"
with: "    type: landd.DisarmRequest\n    type_id: 20100\n"
expect: "spec/dronecan.yaml:{line}:14: outputs.disarm.type_id: data type ID 20100 is com.hobbywing.esc.RawCommand's (the dronecan package's DSDL): choose a free one in 20000..21999"
