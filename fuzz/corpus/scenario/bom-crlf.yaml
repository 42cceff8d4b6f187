name: bom
duration: 1
