<ModelMetadata version="1"><SRS>EPSG:7415</SRS><SRSOrigin>92000;x;0</SRSOrigin></ModelMetadata>
